/* vrc/common.h - export and linkage macros, the result type.
 *
 * Every public header includes this one. It includes only <stddef.h> and
 * <stdint.h>, so vrc's headers never drag third-party headers into a
 * caller's translation unit. */
#ifndef VRC_COMMON_H
#define VRC_COMMON_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) || defined(__CYGWIN__)
#  if defined(VRC_BUILDING_LIBRARY)
#    define VRC_API __declspec(dllexport)
#  elif defined(VRC_STATIC)
#    define VRC_API
#  else
#    define VRC_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__) && __GNUC__ >= 4
#  define VRC_API __attribute__((visibility("default")))
#else
#  define VRC_API
#endif

#ifdef __cplusplus
#  define VRC_BEGIN_DECLS extern "C" {
#  define VRC_END_DECLS }
#else
#  define VRC_BEGIN_DECLS
#  define VRC_END_DECLS
#endif

VRC_BEGIN_DECLS

/** Status of a fallible call: 0 (VRC_OK) on success, negative on failure.
 *  See vrc/errors.h for the codes. */
typedef int32_t vrc_result;

/** Release memory that the library allocated and handed to the caller
 *  (for example the PNG of vrc_image_encode_png_alloc). NULL is fine.
 *  Threading: any thread. */
VRC_API void vrc_free(void *ptr);

VRC_END_DECLS

#endif /* VRC_COMMON_H */
