/*
 * The few calls that differ between POSIX (Linux, macOS) and Windows, in
 * one place, so that a port is one #ifdef here rather than in the kernels.
 *
 *   lg_lib_open(path)      open a shared library (path: UTF-8, absolute);
 *                          NULL on failure
 *   lg_lib_symbol(lib, n)  the address of the exported function n, or NULL
 *   lg_lib_error(buf, n)   why the last lg_lib_open failed, into buf
 *   LG_UNUSED(x)           a parameter a METH_* signature makes us take
 *
 * and the GCC/clang builtins the kernels call, which MSVC's cl lacks
 * (contours.c prefetches, svg.c checks sizes for overflow; the SSE2 paths of
 * weld.c and crossings.c are left out where __SSE2__ is not defined, as
 * with MSVC):
 *
 *   LG_PREFETCH(p)               __builtin_prefetch(p, 0, 2): read, locality 2
 *   lg_mul_overflow_size(a, b, &r), lg_add_overflow_size(a, b, &r)
 *                                __builtin_{mul,add}_overflow on size_t:
 *                                r = a op b, nonzero when it wrapped
 *
 * POSIX: dlopen (RTLD_NOW | RTLD_LOCAL: every symbol resolved at once, none
 * made global) / dlsym / dlerror; link with -ldl on glibc before 2.34.
 * Windows: LoadLibraryExW with the library's own folder searched for its
 * dependencies (embreex ships embree4.dll beside tbb12.dll in embreex.libs)
 * / GetProcAddress / FormatMessage.
 *
 * rays.c uses the dynamic loading; every kernel file takes LG_UNUSED and
 * the builtins from here.  The OBJ reader in obj.c is handed its bytes by
 * Python: linegeo/reading.py maps the file with the mmap module, which is
 * portable, and reads it when it cannot be mapped.
 */
#ifndef LINEGEO_PLATFORM_H
#define LINEGEO_PLATFORM_H
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#define LG_UNUSED(x) ((void)(x))

/* A function kept out of line (a rare branch out of a hot loop's code). */
#if defined(__GNUC__) || defined(__clang__)
#define LG_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define LG_NOINLINE __declspec(noinline)
#else
#define LG_NOINLINE
#endif

/* (-DLG_NO_BUILTINS takes the portable branch with gcc or clang, to test it) */
#if (defined(__GNUC__) || defined(__clang__)) && !defined(LG_NO_BUILTINS)
#define LG_PREFETCH(p) __builtin_prefetch((p), 0, 2)
static inline int lg_mul_overflow_size(size_t a, size_t b, size_t *r) { return __builtin_mul_overflow(a, b, r); }
static inline int lg_add_overflow_size(size_t a, size_t b, size_t *r) { return __builtin_add_overflow(a, b, r); }
#else
#if defined(_M_X64) || defined(_M_IX86)
#include <xmmintrin.h>
#define LG_PREFETCH(p) _mm_prefetch((const char *)(p), _MM_HINT_T1)
#else
#define LG_PREFETCH(p) ((void)(p))
#endif
static inline int lg_mul_overflow_size(size_t a, size_t b, size_t *r)
{
    *r = a * b;
    return a != 0 && *r / a != b;
}
static inline int lg_add_overflow_size(size_t a, size_t b, size_t *r)
{
    *r = a + b;
    return *r < a;
}
#endif

#ifdef _WIN32
#ifndef WIN32_LEAN_AND_MEAN
#define WIN32_LEAN_AND_MEAN
#endif
#include <windows.h>
#include <stdlib.h>

typedef HMODULE lg_lib;

static inline lg_lib lg_lib_open(const char *path)
{
    int n = MultiByteToWideChar(CP_UTF8, 0, path, -1, NULL, 0);
    if (n <= 0)
        return NULL;
    wchar_t *w = (wchar_t *)malloc((size_t)n * sizeof(wchar_t));
    if (!w)
        return NULL;
    MultiByteToWideChar(CP_UTF8, 0, path, -1, w, n);
    /* an absolute path (C:\... or \\server\...): the DLL's own folder first
     * for its dependencies, then the default safe directories (those added
     * by os.add_dll_directory included); a bare name (a system Embree found
     * by ctypes.util.find_library) only the latter, which Windows requires */
    int absolute = (w[0] && w[1] == L':') || (w[0] == L'\\' && w[1] == L'\\');
    HMODULE h = LoadLibraryExW(w, NULL, (absolute ? LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR : 0) |
                                            LOAD_LIBRARY_SEARCH_DEFAULT_DIRS);
    free(w);
    return h;
}

static inline void *lg_lib_symbol(lg_lib lib, const char *name)
{
    FARPROC f = GetProcAddress(lib, name);
    void *p;
    memcpy(&p, &f, sizeof p); /* (a function pointer in a data pointer, as dlsym gives it) */
    return p;
}

static inline const char *lg_lib_error(char *buf, size_t n)
{
    DWORD code = GetLastError();
    DWORD len = FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, code, 0, buf,
                               (DWORD)n, NULL);
    while (len && (buf[len - 1] == '\n' || buf[len - 1] == '\r' || buf[len - 1] == '.'))
        buf[--len] = '\0';
    if (!len)
        snprintf(buf, n, "Windows error %lu", (unsigned long)code);
    return buf;
}

#else /* POSIX */
#include <dlfcn.h>

typedef void *lg_lib;

static inline lg_lib lg_lib_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }

static inline void *lg_lib_symbol(lg_lib lib, const char *name) { return dlsym(lib, name); }

static inline const char *lg_lib_error(char *buf, size_t n)
{
    const char *e = dlerror();
    snprintf(buf, n, "%s", e ? e : "unknown error");
    return buf;
}
#endif

#endif
