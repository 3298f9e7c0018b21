#include "granseg/array.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int gs_array_resize(void *array_ptr, size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size)
        return 0;
    size_t bytes = n * size;
    if (bytes == 0)
        bytes = 1;
    void *old;
    memcpy(&old, array_ptr, sizeof old);
    void *grown = realloc(old, bytes);
    if (!grown)
        return 0;
    memcpy(array_ptr, &grown, sizeof grown);
    return 1;
}
