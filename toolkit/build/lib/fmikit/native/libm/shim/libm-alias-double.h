#define libm_alias_double(from, to)
