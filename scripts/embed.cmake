# Turn a text file into a C source defining `const char NAME[]` with its
# contents, so that the binary carries its default data (wing shape, hover
# wingbeat) and works from any directory.
# Usage: cmake -DIN=file -DOUT=file.c -DNAME=symbol -P embed.cmake
file(READ "${IN}" text)
string(REPLACE "\\" "\\\\" text "${text}")
string(REPLACE "\"" "\\\"" text "${text}")
string(REPLACE "\n" "\\n\"\n\"" text "${text}")
file(WRITE "${OUT}" "/* generated from ${IN} by scripts/embed.cmake */\nconst char ${NAME}[] =\n\"${text}\";\n")
