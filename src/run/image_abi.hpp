#pragma once
// The table of functions the image module (libstrata_image.so, built from
// image_module_oiio.cpp) exports to strata: the only code that calls
// OpenImageIO, kept out of the executable so that a process loads
// OpenImageIO's libraries only when it writes or reads an image
// (image_module.hpp loads it). Plain C across the boundary: no C++ type and
// no exception crosses it; a failure returns nonzero and leaves its reason,
// a NUL-terminated string, in the caller's buffer why[why_size].
#include <stddef.h>

extern "C" {

// Raised whenever the table changes, so that a stale module is refused.
#define STRATA_IMAGE_ABI 1
// The name of the function that returns the table.
#define STRATA_IMAGE_ENTRY "strata_image_module"

enum strata_image_type { STRATA_IMAGE_FLOAT = 0, STRATA_IMAGE_UINT8 = 1 };

struct strata_image_api {
  int abi;  // STRATA_IMAGE_ABI
  // Writes width x height pixels of `channels` interleaved values of `type`
  // to path, in the format its extension names.
  int (*write)(const char* path, int width, int height, int channels, int type, const void* pixels,
               char* why, size_t why_size);
  // Opens an image for reading and gives its size; returns null on failure.
  void* (*open)(const char* path, int* width, int* height, int* channels, char* why,
                size_t why_size);
  // Reads the first three channels of an opened image as float RGB into
  // rgb[width * height * 3].
  int (*read_rgb)(void* image, float* rgb, char* why, size_t why_size);
  // Closes an opened image.
  void (*close)(void* image);
};

typedef const struct strata_image_api* (*strata_image_entry)(void);
}
