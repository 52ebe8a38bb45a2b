/*
 * Drives the native FMI 3.0 FMU of tests/every_type_model.py (Linux: dlopen; Windows: LoadLibrary) through
 * one fixed sequence and prints every status, every value (integers in decimal, floats as their bits,
 * Binaries in hexadecimal) and every logged message, so that the win64 binary under Wine and the linux64
 * one can be compared line by line (tests/test_native_wine.py): the values of every FMI 3.0 type at their
 * edges (an Int64 of -2^63, a UInt64 of 2^63 - 1, 256 bytes of Binary), the messages that print them
 * (a refused UInt64, a refused Binary with its bytes' repr), a step, and the FMU state through its bytes.
 *
 *   every_type_host BINARY INSTANTIATION_TOKEN
 *
 * The value references are the spec's: parameters 0..13, inputs 14..27, outputs 28..41, locals 42..55, in
 * the order Float64, Float32, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean, String,
 * Binary, Enumeration. Exit 0 unless the binary is unusable.
 */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
static void *load_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }
#else
#include <dlfcn.h>
static void *load_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *name) { return dlsym(lib, name); }
#endif

#include "fmi3FunctionTypes.h"

enum { T_F64, T_F32, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_I64, T_U64, T_BOOL, T_STR, T_BIN, T_ENUM };
#define P(t) ((fmi3ValueReference)(t))
#define U(t) ((fmi3ValueReference)(14 + (t)))
#define Y(t) ((fmi3ValueReference)(28 + (t)))
#define L(t) ((fmi3ValueReference)(42 + (t)))

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env, (void)category;
    printf("msg %d %s\n", (int)status, message ? message : "");
}

static struct {
    fmi3GetFloat64TYPE *GetFloat64;
    fmi3GetFloat32TYPE *GetFloat32;
    fmi3SetFloat32TYPE *SetFloat32;
    fmi3GetInt8TYPE *GetInt8;
    fmi3SetInt8TYPE *SetInt8;
    fmi3GetUInt8TYPE *GetUInt8;
    fmi3SetUInt8TYPE *SetUInt8;
    fmi3GetInt16TYPE *GetInt16;
    fmi3SetInt16TYPE *SetInt16;
    fmi3GetUInt16TYPE *GetUInt16;
    fmi3SetUInt16TYPE *SetUInt16;
    fmi3GetInt32TYPE *GetInt32;
    fmi3GetUInt32TYPE *GetUInt32;
    fmi3SetUInt32TYPE *SetUInt32;
    fmi3GetInt64TYPE *GetInt64;
    fmi3SetInt64TYPE *SetInt64;
    fmi3GetUInt64TYPE *GetUInt64;
    fmi3SetUInt64TYPE *SetUInt64;
    fmi3GetBooleanTYPE *GetBoolean;
    fmi3GetStringTYPE *GetString;
    fmi3GetBinaryTYPE *GetBinary;
    fmi3SetBinaryTYPE *SetBinary;
} f;

static void bits(double x) {
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    printf(" %016llx", (unsigned long long)u);
}

/* every output and local, one line each kind: "get <what> <status> <values>" */
static void get_all(fmi3Instance c, const char *when) {
    fmi3ValueReference vr[2];
    int k;
    printf("values %s\n", when);
    for (k = 0; k < 2; k++) {
        fmi3Float64 d;
        fmi3Float32 s;
        fmi3Int8 i8;
        fmi3UInt8 u8;
        fmi3Int16 i16;
        fmi3UInt16 u16;
        fmi3Int32 i32;
        fmi3UInt32 u32;
        fmi3Int64 i64[2];
        fmi3UInt64 u64;
        fmi3Boolean b;
        fmi3String t;
        fmi3Binary bin;
        size_t size = 0, j;
        int st;
        vr[0] = k ? L(T_F64) : Y(T_F64);
        st = f.GetFloat64(c, vr, 1, &d, 1);
        printf("get f64 %d", st), bits(d), printf("\n");
        vr[0] = k ? L(T_F32) : Y(T_F32);
        st = f.GetFloat32(c, vr, 1, &s, 1);
        printf("get f32 %d", st), bits((double)s), printf("\n");
        vr[0] = k ? L(T_I8) : Y(T_I8);
        st = f.GetInt8(c, vr, 1, &i8, 1);
        printf("get i8 %d %d\n", st, (int)i8);
        vr[0] = k ? L(T_U8) : Y(T_U8);
        st = f.GetUInt8(c, vr, 1, &u8, 1);
        printf("get u8 %d %u\n", st, (unsigned)u8);
        vr[0] = k ? L(T_I16) : Y(T_I16);
        st = f.GetInt16(c, vr, 1, &i16, 1);
        printf("get i16 %d %d\n", st, (int)i16);
        vr[0] = k ? L(T_U16) : Y(T_U16);
        st = f.GetUInt16(c, vr, 1, &u16, 1);
        printf("get u16 %d %u\n", st, (unsigned)u16);
        vr[0] = k ? L(T_I32) : Y(T_I32);
        st = f.GetInt32(c, vr, 1, &i32, 1);
        printf("get i32 %d %ld\n", st, (long)i32);
        vr[0] = k ? L(T_U32) : Y(T_U32);
        st = f.GetUInt32(c, vr, 1, &u32, 1);
        printf("get u32 %d %lu\n", st, (unsigned long)u32);
        vr[0] = k ? L(T_I64) : Y(T_I64);
        vr[1] = k ? L(T_ENUM) : Y(T_ENUM);                 /* fmi3GetInt64 reads an Enumeration too */
        st = f.GetInt64(c, vr, 2, i64, 2);
        printf("get i64 %d %lld %lld\n", st, (long long)i64[0], (long long)i64[1]);
        vr[0] = k ? L(T_U64) : Y(T_U64);
        st = f.GetUInt64(c, vr, 1, &u64, 1);
        printf("get u64 %d %llu\n", st, (unsigned long long)u64);
        vr[0] = k ? L(T_BOOL) : Y(T_BOOL);
        st = f.GetBoolean(c, vr, 1, &b, 1);
        printf("get b %d %d\n", st, b ? 1 : 0);
        vr[0] = k ? L(T_STR) : Y(T_STR);
        st = f.GetString(c, vr, 1, &t, 1);
        printf("get s %d %s\n", st, t ? t : "(null)");
        vr[0] = k ? L(T_BIN) : Y(T_BIN);
        st = f.GetBinary(c, vr, 1, &size, &bin, 1);
        printf("get bin %d %lu ", st, (unsigned long)size);
        for (j = 0; st == fmi3OK && j < size; j++) printf("%02x", bin[j]);
        printf("\n");
    }
}

#define LOAD(name)                                                                                  \
    fmi3##name##TYPE *name = (fmi3##name##TYPE *)symbol(lib, "fmi3" #name);                           \
    if (!name) { fprintf(stderr, "fmi3" #name " not exported\n"); return 2; }
#define LOAD_F(name)                                                                                \
    f.name = (fmi3##name##TYPE *)symbol(lib, "fmi3" #name);                                           \
    if (!f.name) { fprintf(stderr, "fmi3" #name " not exported\n"); return 2; }

int main(int argc, char **argv) {
    static fmi3Byte blob[257], bytes[1 << 16];
    fmi3ValueReference vr[8];
    const fmi3Binary blobs[1] = {blob};
    size_t sizes[1] = {256}, n = 0;
    fmi3FMUState saved = NULL, restored = NULL;
    fmi3Instance c;
    void *lib;
    int i;
    if (argc != 3) {
        fprintf(stderr, "usage: every_type_host BINARY INSTANTIATION_TOKEN\n");
        return 2;
    }
    lib = load_library(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 2;
    }
    for (i = 0; i < 257; i++) blob[i] = (fmi3Byte)i;
    {
        LOAD(InstantiateCoSimulation) LOAD(FreeInstance) LOAD(EnterInitializationMode) LOAD(ExitInitializationMode)
        LOAD(DoStep) LOAD(GetFMUState) LOAD(SetFMUState) LOAD(FreeFMUState) LOAD(SerializedFMUStateSize)
        LOAD(SerializeFMUState) LOAD(DeserializeFMUState)
        LOAD_F(GetFloat64) LOAD_F(GetFloat32) LOAD_F(SetFloat32) LOAD_F(GetInt8) LOAD_F(SetInt8) LOAD_F(GetUInt8)
        LOAD_F(SetUInt8) LOAD_F(GetInt16) LOAD_F(SetInt16) LOAD_F(GetUInt16) LOAD_F(SetUInt16) LOAD_F(GetInt32)
        LOAD_F(GetUInt32) LOAD_F(SetUInt32) LOAD_F(GetInt64) LOAD_F(SetInt64) LOAD_F(GetUInt64) LOAD_F(SetUInt64)
        LOAD_F(GetBoolean) LOAD_F(GetString) LOAD_F(GetBinary) LOAD_F(SetBinary)
        c = InstantiateCoSimulation("w", argv[2], NULL, fmi3False, fmi3True, fmi3False, fmi3False, NULL, 0, NULL,
                                    logger, NULL);
        if (!c) {
            fprintf(stderr, "fmi3InstantiateCoSimulation returned NULL\n");
            return 2;
        }
        printf("init %d\n", EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
        {
            fmi3Int64 x = INT64_MIN;
            vr[0] = P(T_I64);
            printf("set p_i64 %d\n", f.SetInt64(c, vr, 1, &x, 1));
        }
        printf("exit %d\n", ExitInitializationMode(c));
        {
            fmi3Int8 i8 = -100;
            fmi3UInt8 u8 = 255;
            fmi3Int16 i16 = INT16_MIN;
            fmi3UInt16 u16 = 65535;
            fmi3UInt32 u32 = 4294967295u;
            fmi3Int64 i64 = INT64_MIN;
            fmi3UInt64 u64 = 9223372036854775807ull;
            fmi3Float32 f32 = -9.99e29f;
            vr[0] = U(T_I8), printf("set u_i8 %d\n", f.SetInt8(c, vr, 1, &i8, 1));
            vr[0] = U(T_U8), printf("set u_u8 %d\n", f.SetUInt8(c, vr, 1, &u8, 1));
            vr[0] = U(T_I16), printf("set u_i16 %d\n", f.SetInt16(c, vr, 1, &i16, 1));
            vr[0] = U(T_U16), printf("set u_u16 %d\n", f.SetUInt16(c, vr, 1, &u16, 1));
            vr[0] = U(T_U32), printf("set u_u32 %d\n", f.SetUInt32(c, vr, 1, &u32, 1));
            vr[0] = U(T_I64), printf("set u_i64 %d\n", f.SetInt64(c, vr, 1, &i64, 1));
            vr[0] = U(T_U64), printf("set u_u64 %d\n", f.SetUInt64(c, vr, 1, &u64, 1));
            vr[0] = U(T_F32), printf("set u_f32 %d\n", f.SetFloat32(c, vr, 1, &f32, 1));
            vr[0] = U(T_BIN), printf("set u_bin %d\n", f.SetBinary(c, vr, 1, sizes, blobs, 1));
        }
        get_all(c, "set");
        {   /* refused: each message prints the value given and the one kept */
            fmi3Int8 i8 = 101;
            fmi3UInt64 u64 = 18446744073709551615ull;
            fmi3UInt32 u32 = 5;
            fmi3Float32 f32 = 3e38f;
            size_t long_size[1] = {257};
            vr[0] = U(T_I8), printf("refused u_i8 %d\n", f.SetInt8(c, vr, 1, &i8, 1));
            vr[0] = U(T_U64), printf("refused u_u64 %d\n", f.SetUInt64(c, vr, 1, &u64, 1));
            vr[0] = P(T_U64), printf("refused p_u64 %d\n", f.SetUInt64(c, vr, 1, &u64, 1));
            vr[0] = P(T_U32), printf("refused p_u32 %d\n", f.SetUInt32(c, vr, 1, &u32, 1));
            vr[0] = U(T_F32), printf("refused u_f32 %d\n", f.SetFloat32(c, vr, 1, &f32, 1));
            vr[0] = U(T_BIN), printf("refused u_bin %d\n", f.SetBinary(c, vr, 1, long_size, blobs, 1));
        }
        printf("step %d\n", DoStep(c, 0.0, 0.1, fmi3True, NULL, NULL, NULL, NULL));
        get_all(c, "step");
        printf("save %d\n", GetFMUState(c, &saved));
        printf("size %d\n", SerializedFMUStateSize(c, saved, &n));
        if (n > sizeof bytes) return 2;
        printf("serialize %d\n", SerializeFMUState(c, saved, bytes, n));
        printf("step %d\n", DoStep(c, 0.1, 0.1, fmi3True, NULL, NULL, NULL, NULL));
        {
            fmi3UInt64 u64 = 1;
            vr[0] = U(T_U64), printf("set u_u64 %d\n", f.SetUInt64(c, vr, 1, &u64, 1));
        }
        printf("deserialize %d\n", DeserializeFMUState(c, bytes, n, &restored));
        printf("restore %d\n", SetFMUState(c, restored));
        get_all(c, "restored");
        FreeFMUState(c, &saved);
        FreeFMUState(c, &restored);
        FreeInstance(c);
    }
    printf("end\n");
    return 0;
}
