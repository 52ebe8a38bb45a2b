/*
 * Portable file and text helpers (pyfmu_files.h).
 */
#define _GNU_SOURCE
#include "pyfmu_files.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <sys/stat.h>
#endif

void pf_appendf(char *buf, size_t size, const char *fmt, ...) {
    size_t n = strlen(buf);
    if (n + 1 >= size) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + n, size - n, fmt, ap);
    va_end(ap);
}

#ifdef _WIN32
wchar_t *pf_widen(const char *utf8) {
    int n = MultiByteToWideChar(CP_UTF8, 0, utf8, -1, NULL, 0);
    if (n <= 0) return NULL;
    wchar_t *w = (wchar_t *)malloc((size_t)n * sizeof(wchar_t));
    if (w) MultiByteToWideChar(CP_UTF8, 0, utf8, -1, w, n);
    return w;
}
FILE *pf_open_file(const char *path) {
    wchar_t *w = pf_widen(path);
    FILE *f = w ? _wfopen(w, L"rb") : NULL;
    free(w);
    return f;
}
int pf_is_dir(const char *path) {
    wchar_t *w = pf_widen(path);
    DWORD a = w ? GetFileAttributesW(w) : INVALID_FILE_ATTRIBUTES;
    free(w);
    return a != INVALID_FILE_ATTRIBUTES && (a & FILE_ATTRIBUTE_DIRECTORY);
}
int pf_is_file(const char *path) {
    wchar_t *w = pf_widen(path);
    DWORD a = w ? GetFileAttributesW(w) : INVALID_FILE_ATTRIBUTES;
    free(w);
    return a != INVALID_FILE_ATTRIBUTES && !(a & FILE_ATTRIBUTE_DIRECTORY);
}
#else
FILE *pf_open_file(const char *path) { return fopen(path, "rb"); }
int pf_is_dir(const char *path) { struct stat st; return stat(path, &st) == 0 && S_ISDIR(st.st_mode); }
int pf_is_file(const char *path) { struct stat st; return stat(path, &st) == 0 && S_ISREG(st.st_mode); }
#endif

/* Whole file as a NUL-terminated string (NULL if unreadable or larger than max_size). */
char *pf_read_text(const char *path, size_t max_size) {
    FILE *f = pf_open_file(path);
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *s = (char *)malloc(cap + 1);
    while (s) {
        size_t got = fread(s + n, 1, cap - n, f);
        n += got;
        if (n < cap) break;
        if (cap >= max_size) { free(s); s = NULL; break; }
        cap *= 2;
        char *t = (char *)realloc(s, cap + 1);
        if (!t) { free(s); s = NULL; break; }
        s = t;
    }
    fclose(f);
    if (s) s[n] = 0;
    return s;
}

void pf_join(char *out, size_t size, const char *dir, const char *name) {
    size_t n = strlen(dir);
    if (n > 0 && (dir[n - 1] == '/' || dir[n - 1] == '\\')) snprintf(out, size, "%s%s", dir, name);
    else snprintf(out, size, "%s%c%s", dir, PATH_SEP, name);
}

void pf_dirname(char *path) {
    char *a = strrchr(path, '/');
#ifdef _WIN32
    char *b = strrchr(path, '\\');
    if (b > a) a = b;
#endif
    if (a) *a = 0;
}

const char *pf_basename(const char *path) {
    const char *a = strrchr(path, '/');
#ifdef _WIN32
    const char *b = strrchr(path, '\\');
    if (b > a) a = b;
#endif
    return a ? a + 1 : path;
}

void pf_trim(char *s) {
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = 0;
    size_t i = 0;
    while (s[i] && isspace((unsigned char)s[i])) i++;
    if (i) memmove(s, s + i, n - i + 1);
}

/* The rest of the line at p, trimmed, into out; the end of that line (NULL: the text's). */
static const char *rest_of_line(const char *p, char *out, size_t size) {
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    if (n >= size) n = size - 1;
    memcpy(out, p, n);
    out[n] = 0;
    pf_trim(out);
    return e;
}

/* First line of `text` that is neither empty nor a comment (#), trimmed, into out. */
int pf_first_entry(const char *text, char *out, size_t size) {
    const char *p = text;
    while (p && *p) {
        const char *e = rest_of_line(p, out, size);
        if (out[0] && out[0] != '#') return 1;
        p = e ? e + 1 : NULL;
    }
    return 0;
}

/* Value of `key=value` in a key=value file text, trimmed. */
int pf_key_value(const char *text, const char *key, char *out, size_t size) {
    size_t k = strlen(key);
    const char *p = text;
    while (p && *p) {
        while (*p == ' ' || *p == '\t') p++;
        if (strncmp(p, key, k) == 0) {
            const char *q = p + k;
            while (*q == ' ' || *q == '\t') q++;
            if (*q == '=') {
                rest_of_line(q + 1, out, size);
                return 1;
            }
        }
        p = strchr(p, '\n');
        if (p) p++;
    }
    return 0;
}

/* File name of this binary (dladdr / GetModuleFileName). */
int pf_own_path(char *out, size_t size) {
#ifdef _WIN32
    HMODULE self = NULL;
    wchar_t w[PATH_MAX_LEN];
    if (!GetModuleHandleExW(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCWSTR)(void *)&pf_own_path, &self))
        return 0;
    DWORD n = GetModuleFileNameW(self, w, PATH_MAX_LEN);
    if (n == 0 || n >= PATH_MAX_LEN) return 0;
    return WideCharToMultiByte(CP_UTF8, 0, w, -1, out, (int)size, NULL, NULL) > 0;
#else
    Dl_info info;
    if (!dladdr((void *)&pf_own_path, &info) || !info.dli_fname) return 0;
    snprintf(out, size, "%s", info.dli_fname);
    return 1;
#endif
}

/* Model identifier = this binary's file name without its extension. */
int pf_model_identifier(char *out, size_t size) {
    char path[PATH_MAX_LEN];
    if (!pf_own_path(path, sizeof path)) return 0;
    snprintf(out, size, "%s", pf_basename(path));
    char *dot = strrchr(out, '.');
    if (dot && dot != out) *dot = 0;
    return out[0] != 0;
}
