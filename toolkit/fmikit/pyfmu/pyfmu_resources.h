/*
 * The resources folder of an FMU from what the importer passes: a file URI (FMI 2.0's
 * fmuResourceLocation, RFC 8089: file:///abs, file:/abs, file://localhost/abs, percent-encoded UTF-8,
 * Windows' file:///C:/x and file:/C:/x) or a folder path (FMI 3.0's resourcePath: absolute, the trailing
 * separator optional; a file URI too). Out: a folder path without its trailing separator; 0 with the
 * reason in why otherwise.
 */
#ifndef PYFMU_RESOURCES_H
#define PYFMU_RESOURCES_H

#include <stddef.h>

int pf_resources_from_uri(const char *uri, char *out, size_t size, char *why, size_t why_size);
int pf_resources_from_path(const char *path, char *out, size_t size, char *why, size_t why_size);

#endif
