/* moldseg — what the library exports.
 *
 * The library is built with hidden symbols by default; MS_API marks the
 * public functions and tables declared in include/moldseg/. Everything
 * else (src/) stays private to libmoldseg.
 */
#ifndef MOLDSEG_API_H
#define MOLDSEG_API_H

#if defined(__GNUC__) || defined(__clang__)
#define MS_API __attribute__((visibility("default")))
#else
#define MS_API
#endif

#endif /* MOLDSEG_API_H */
