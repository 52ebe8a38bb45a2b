/*
 * Where an FMU's resources folder is (pyfmu_resources.h): FMI 2.0's fmuResourceLocation, a file URI,
 * and FMI 3.0's resourcePath, a folder path (or a file URI), decoded into a folder path.
 */
#include "pyfmu_resources.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

/* "file:" in any case: a file URI */
static int is_file_uri(const char *s) {
    return tolower((unsigned char)s[0]) == 'f' && tolower((unsigned char)s[1]) == 'i' &&
           tolower((unsigned char)s[2]) == 'l' && tolower((unsigned char)s[3]) == 'e' && s[4] == ':';
}

/* The folder path out (n bytes) in the platform's form: Windows separators '\\', no trailing separator
 * but a root's. */
static void without_trailing_separator(char *out, size_t n) {
#ifdef _WIN32
    for (size_t i = 0; i < n; i++) if (out[i] == '/') out[i] = '\\';
    while (n > 3 && out[n - 1] == '\\') out[--n] = 0;
#else
    while (n > 1 && out[n - 1] == '/') out[--n] = 0;
#endif
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Accepts file:///abs, file:/abs, file://localhost/abs (RFC 8089), percent-encoded bytes (UTF-8), and the
 * Windows forms file:///C:/x, file:/C:/x (drive letter; ':' or '|'). Returns 0 with a reason otherwise. */
int pf_resources_from_uri(const char *uri, char *out, size_t size, char *why, size_t why_size) {
    if (!uri) { snprintf(why, why_size, "fmuResourceLocation is NULL"); return 0; }
    if (!uri[0]) { snprintf(why, why_size, "fmuResourceLocation is empty"); return 0; }
    if (!is_file_uri(uri)) {
        snprintf(why, why_size, "fmuResourceLocation \"%.200s\" is not a file URI (expected file:///path)", uri);
        return 0;
    }
    const char *p = uri + 5;
    if (p[0] == '/' && p[1] == '/') {
        const char *host = p + 2;
        const char *slash = strchr(host, '/');
        size_t hlen = slash ? (size_t)(slash - host) : strlen(host);
        if (!(hlen == 0 || (hlen == 9 && (strncmp(host, "localhost", 9) == 0 || strncmp(host, "LOCALHOST", 9) == 0)))) {
            snprintf(why, why_size, "fmuResourceLocation \"%.200s\": host \"%.*s\" is not supported "
                     "(only a local path: file:///path or file://localhost/path)", uri, (int)(hlen > 100 ? 100 : hlen), host);
            return 0;
        }
        if (!slash) { snprintf(why, why_size, "fmuResourceLocation \"%.200s\" has no path", uri); return 0; }
        p = slash;
    }
    if (p[0] != '/') {
        snprintf(why, why_size, "fmuResourceLocation \"%.200s\" is not an absolute file URI "
                 "(expected file:///path, file:/path or file://localhost/path)", uri);
        return 0;
    }
    size_t n = 0;
    for (const char *q = p; *q; q++) {
        char c = *q;
        if (c == '?' || c == '#') break;   /* query or fragment: not part of the path */
        if (c == '%') {
            int hi = hexval(q[1]), lo = hi < 0 ? -1 : hexval(q[2]);
            if (hi < 0 || lo < 0) {
                snprintf(why, why_size, "fmuResourceLocation \"%.200s\": bad percent-encoding at \"%.3s\"", uri, q);
                return 0;
            }
            c = (char)(hi * 16 + lo);
            if (c == 0) { snprintf(why, why_size, "fmuResourceLocation \"%.200s\" encodes a NUL byte", uri); return 0; }
            q += 2;
        }
        if (n + 1 >= size) { snprintf(why, why_size, "fmuResourceLocation is too long"); return 0; }
        out[n++] = c;
    }
    out[n] = 0;
#ifdef _WIN32
    /* /C:/x or /C|/x -> C:\x */
    if (isalpha((unsigned char)out[1]) && (out[2] == ':' || out[2] == '|') && (out[3] == '/' || out[3] == 0)) {
        memmove(out, out + 1, n);
        n--;
        out[1] = ':';
        if (!out[2]) { out[2] = '\\'; out[3] = 0; n = 3; }
    }
#endif
    without_trailing_separator(out, n);
    return 1;
}

/* resourcePath (an absolute folder path, trailing separator optional; or a file URI) -> a folder path
 * without the trailing separator. 0 with a reason. */
int pf_resources_from_path(const char *path, char *out, size_t size, char *why, size_t why_size) {
    if (!path) {
        snprintf(why, why_size, "resourcePath is NULL: this FMU needs its resources folder (its Python model "
                 "is there); pass the absolute path of the extracted FMU's resources folder");
        return 0;
    }
    if (!path[0]) { snprintf(why, why_size, "resourcePath is empty (expected the absolute path of the resources folder)"); return 0; }
    if (is_file_uri(path)) return pf_resources_from_uri(path, out, size, why, why_size);
    size_t n = strlen(path);
    if (n + 1 >= size) { snprintf(why, why_size, "resourcePath is too long"); return 0; }
#ifdef _WIN32
    int absolute = (isalpha((unsigned char)path[0]) && path[1] == ':' && (path[2] == '\\' || path[2] == '/')) ||
                   ((path[0] == '\\' || path[0] == '/') && (path[1] == '\\' || path[1] == '/'));
#else
    int absolute = path[0] == '/';
#endif
    if (!absolute) {
        snprintf(why, why_size, "resourcePath \"%.300s\" is not an absolute path", path);
        return 0;
    }
    memcpy(out, path, n + 1);
    without_trailing_separator(out, n);
    return 1;
}
