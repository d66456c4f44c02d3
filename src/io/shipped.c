/* The data compiled into the library (shipped.h): the Eristalis wing shape
 * and the standard hovering wingbeat. */
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/wing_table.h"
#include "bemfit/kin/wing.h"

extern const char bem_data_eristalis_wing[];
extern const char bem_data_hover[];

bem_status bem_wing_shape_default(bem_wing_shape *shape, bem_error *err)
{
    return bem_wing_shape_load_mem("eristalis_wing.csv (built in)", bem_data_eristalis_wing,
                                   strlen(bem_data_eristalis_wing), shape, err);
}

const char *bem_hover_csv(void) { return bem_data_hover; }
