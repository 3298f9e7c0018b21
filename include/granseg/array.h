/// Growing a heap array through a generic helper that serves arrays of several types.
#ifndef GRANSEG_ARRAY_H
#define GRANSEG_ARRAY_H

#include <stddef.h>

/// Reallocates the array whose pointer is at `array_ptr` (the address of any object pointer,
/// a `double **` or a `struct x **`) to `n` elements of `size` bytes (at least one byte) and
/// stores the new pointer there. Returns 1, or 0 when the memory is not there or n * size
/// overflows; the array is then unchanged. The pointer is read and written as bytes (every
/// object pointer has one representation on POSIX systems): storing through a `void **` into
/// a `double *` is undefined behaviour in C.
int gs_array_resize(void *array_ptr, size_t n, size_t size);

#endif
