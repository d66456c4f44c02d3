# shellcheck shell=bash
# Help and parsing come from the same option tables (src/cli/options.h):
# every command's --help exits 0 on standard output, names each option
# once, and every option it names is one the parser knows; every command
# accepts -q (and --help, from any position before --).

commands=$(run_bemfit --help | sed -n '/^Commands:/,/^$/s/^  \([a-z]*\) .*/\1/p' | grep -v '^help$')
if custom "the command list" --accepted; then
    if [ "$(printf '%s\n' "$commands" | wc -l)" -ge 16 ]; then pass
    else fail "the command list" "got: $commands"; fi
fi

for c in $commands; do
    check "$c --help" 0 "" --stdout-regex "^Usage: bemfit $c" -- "$c" --help
    check "$c: -q accepted" 2 "^bemfit $c: unknown option '--zz-not-an-option'$" --stdout-empty \
        -- "$c" -q --zz-not-an-option
    check "$c: --help after other arguments" 0 "" --stdout-regex "^Usage: bemfit $c" \
        -- "$c" -q --zz-not-an-option --help
    # The options the help lists: "  --name ..." or "  -x, --name ...".
    run_bemfit "$c" --help 2>/dev/null |
        sed -n 's/^  \(-[a-z], \)\{0,1\}\(--[a-z0-9-]*\).*/\2/p' >"opts_$c"
    if custom "$c: each option listed once" --accepted; then
        dup=$(sort "opts_$c" | uniq -d | tr '\n' ' ')
        if [ -s "opts_$c" ] && [ -z "$dup" ]; then pass
        else fail "$c: each option listed once" "listed twice, or none: '$dup'"; fi
    fi
    while read -r opt; do
        [ "$opt" = --help ] && continue
        # A value option takes the next argument as its value, a flag leaves
        # it to be an unknown option; either way the option itself is known,
        # and the last unknown option stops the command before it runs.
        if custom "$c $opt: known to the parser" --accepted; then
            run_bemfit "$c" "$opt" --zz-value --zz-not-an-option </dev/null >out 2>err
            if grep -q "unknown option '$opt'" err; then
                fail "$c $opt: known to the parser" "stderr: $(head -c 300 err)"
            else pass; fi
        fi
    done <"opts_$c"
done
