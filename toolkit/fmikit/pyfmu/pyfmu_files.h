/*
 * Portable file and text helpers of the Python FMU binaries: UTF-8 paths on every platform (wide
 * Windows APIs), small files read whole, the `key=value` and first-entry forms of the binary's text
 * files, and this binary's own file name (its model identifier).
 */
#ifndef PYFMU_FILES_H
#define PYFMU_FILES_H

#include <stddef.h>
#include <stdio.h>

#ifdef _WIN32
#include <wchar.h>
#define PATH_SEP '\\'
#else
#define PATH_SEP '/'
#endif

#define PATH_MAX_LEN 4096
#define WHY_LEN 8192   /* a reason, e.g. every Python runtime candidate tried */

/* printf-style append to the NUL-terminated text in buf */
void pf_appendf(char *buf, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
#ifdef _WIN32
wchar_t *pf_widen(const char *utf8);   /* malloc'ed UTF-16 copy (NULL on failure) */
#endif
FILE *pf_open_file(const char *path);   /* for reading, binary */
int pf_is_dir(const char *path);
int pf_is_file(const char *path);
/* Whole file as a NUL-terminated string (NULL if unreadable or larger than max_size); free() it. */
char *pf_read_text(const char *path, size_t max_size);
/* dir + separator + name into out (no second separator after one that ends dir) */
void pf_join(char *out, size_t size, const char *dir, const char *name);
void pf_dirname(char *path);                 /* in place: the folder of path */
const char *pf_basename(const char *path);   /* the last component */
void pf_trim(char *s);                        /* in place: no leading or trailing white space */
/* First line of `text` that is neither empty nor a comment (#), trimmed, into out. */
int pf_first_entry(const char *text, char *out, size_t size);
/* Value of `key=value` in a key=value file text, trimmed. */
int pf_key_value(const char *text, const char *key, char *out, size_t size);
/* File name of this binary (dladdr / GetModuleFileName). */
int pf_own_path(char *out, size_t size);
/* Model identifier = this binary's file name without its extension. */
int pf_model_identifier(char *out, size_t size);

#endif
