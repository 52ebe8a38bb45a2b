/*
 * The slave object of an instance, through the Python C API (pyfmu_slave.h).
 */
#include "pyfmu_slave.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One module per interpreter, shared by every fmikit FMU binary of the process (of any FMI version or
 * build): its code must not change without a new name. */
#define RUNTIME_MODULE "_fmikit_runtime_1"

/* Python code run once per interpreter: loads the model under a module name unique to the FMU. */
static const char RUNTIME_CODE[] =
    "import hashlib, importlib.util, os, sys, traceback\n"
    "def _ensure_pythonfmu(resources):\n"
    "    try:\n"
    "        import pythonfmu\n"
    "        return\n"
    "    except ImportError:\n"
    "        pass\n"
    "    init = os.path.join(resources, 'pythonfmu', '__init__.py')\n"
    "    if not os.path.isfile(init):\n"
    "        raise ImportError('pythonfmu is not importable here and the FMU bundles no copy (' + init + ')')\n"
    "    spec = importlib.util.spec_from_file_location('pythonfmu', init,\n"
    "                                                  submodule_search_locations=[os.path.dirname(init)])\n"
    "    mod = importlib.util.module_from_spec(spec)\n"
    "    sys.modules['pythonfmu'] = mod\n"
    "    try:\n"
    "        spec.loader.exec_module(mod)\n"
    "    except BaseException:\n"
    "        sys.modules.pop('pythonfmu', None)\n"
    "        raise\n"
    "def create(resources, module, model_identifier, guid, instance_name, visible):\n"
    "    resources = os.fsdecode(resources)\n"
    "    name = '_fmikit_%s_%s' % (model_identifier, hashlib.sha256(guid.encode('utf-8')).hexdigest()[:16])\n"
    "    mod = sys.modules.get(name)\n"
    "    if mod is None:\n"
    "        path = os.path.join(resources, module + '.py')\n"
    "        _ensure_pythonfmu(resources)\n"
    "        spec = importlib.util.spec_from_file_location(name, path)\n"
    "        mod = importlib.util.module_from_spec(spec)\n"
    "        sys.modules[name] = mod\n"
    "        try:\n"
    "            spec.loader.exec_module(mod)\n"
    "        except BaseException:\n"
    "            sys.modules.pop(name, None)\n"
    "            raise\n"
    "    cls = getattr(mod, model_identifier, None)\n"
    "    if not isinstance(cls, type):\n"
    "        raise LookupError('%s defines no class %s (the model identifier)' % (mod.__file__, model_identifier))\n"
    "    return cls, cls(instance_name=instance_name, resources=resources, visible=bool(visible))\n"
    "def describe(exc):\n"
    "    return ''.join(traceback.format_exception_only(type(exc), exc)).strip()\n";


int pf_bind_helpers(char *why, size_t why_size) {
    int g = py.GILState_Ensure();
    int ok = 0;
    PyObj *mod = py.Import_AddModule(RUNTIME_MODULE);   /* borrowed */
    PyObj *d = mod ? py.Module_GetDict(mod) : NULL;    /* borrowed */
    if (d && !py.Dict_GetItemString(d, "create")) {
        PyObj *r = py.Run_StringFlags(RUNTIME_CODE, 257 /* Py_file_input */, d, d, NULL);
        if (r) py.DecRef(r);
    }
    PyObj *load = d ? py.Dict_GetItemString(d, "create") : NULL;
    PyObj *desc = d ? py.Dict_GetItemString(d, "describe") : NULL;
    if (load && desc) {
        py.IncRef(load); py.IncRef(desc);
        py.create = load; py.describe = desc;
        ok = 1;
    } else {
        snprintf(why, why_size, "the runtime helper could not be set up in the Python interpreter");
    }
    if (py.Err_Occurred()) py.Err_Clear();
    py.GILState_Release(g);
    return ok;
}

#define PF_SLAVE_NAME_TEXT(id, name) name,
static const char *const SLAVE_NAMES[PF_N_SLAVE_NAMES] = {PF_SLAVE_NAMES(PF_SLAVE_NAME_TEXT)};
#undef PF_SLAVE_NAME_TEXT

static void intern_names(pf_slave *sl) {
    for (int i = 0; i < PF_N_SLAVE_NAMES; i++) sl->names[i] = py.Unicode_InternFromString(SLAVE_NAMES[i]);
    for (int id = 0; id < PF_N_TYPES; id++) {
        sl->getters[id] = py.Unicode_InternFromString(PF_TYPE_ROWS[id].getter);
        sl->setters[id] = py.Unicode_InternFromString(PF_TYPE_ROWS[id].setter);
    }
}

/* The type and size of each value reference from the class's _META and _ELEMENTS; none for a slave
 * without _META. */
static void read_types(pf_slave *sl) {
    PyObj *meta = py.Object_GetAttrString(sl->cls, "_META");
    if (meta) {
        PyObj *vals = py.Object_GetAttrString(sl->obj, "_fmi_values");
        if (vals) {
            py_ssize n = py.List_Size(vals);
            if (n >= 0) {
                sl->n_vars = (long)n;
                sl->types = (unsigned char *)calloc((size_t)n + 1, 1);
                sl->counts = (unsigned *)calloc((size_t)n + 1, sizeof *sl->counts);
                if (!sl->counts) { free(sl->types); sl->types = NULL; }
            }
            py.DecRef(vals);
        }
        PyObj *elements = py.Object_GetAttrString(sl->cls, "_ELEMENTS");
        if (!elements) py.Err_Clear();   /* a slave without arrays: one value per reference */
        for (long vr = 0; sl->types && vr < sl->n_vars; vr++) {
            PyObj *ix = py.Long_FromLong(vr);
            PyObj *name = py.Unicode_InternFromString("__getitem__");
            PyObj *m = (ix && name) ? py.Object_CallMethodObjArgs(meta, name, ix, NULL) : NULL;
            PyObj *kind = m ? py.Object_GetAttrString(m, "kind") : NULL;
            const char *k = kind ? py.Unicode_AsUTF8(kind) : NULL;
            sl->types[vr] = (unsigned char)(k ? pf_type_of_kind(k) : PF_UNKNOWN_TYPE);
            /* the class's _ELEMENTS (fmikit.slave): n at the first scalar of an array of n, 0 at its others */
            PyObj *c = elements ? py.Object_CallMethodObjArgs(elements, name, ix, NULL) : NULL;
            long n = c ? py.Long_AsLong(c) : 1;
            if (py.Err_Occurred()) { py.Err_Clear(); n = 1; }
            sl->counts[vr] = n >= 0 ? (unsigned)n : 1u;
            sl->has_arrays |= sl->counts[vr] != 1;
            PyObj *tmp[] = {ix, name, m, kind, c};
            for (size_t i = 0; i < 5; i++) if (tmp[i]) py.DecRef(tmp[i]);
        }
        if (elements) py.DecRef(elements);
        py.DecRef(meta);
    }
    if (py.Err_Occurred()) py.Err_Clear();
}

int pf_slave_create(pf_slave *sl, const char *resources, const char *module, const char *model_id,
                    const char *token, const char *instance_name, int visible, int read,
                    void (*report)(void *ctx), void *ctx) {
    PyObj *res = py.Bytes_FromStringAndSize(resources, (py_ssize)strlen(resources));   /* os.fsdecode'd */
    PyObj *mod = py.Unicode_FromString(module);
    PyObj *mid = py.Unicode_FromString(model_id);
    PyObj *tok = py.Unicode_FromString(token);
    PyObj *name = py.Unicode_FromString(instance_name);
    PyObj *vis = py.Bool_FromLong(visible ? 1 : 0);
    PyObj *pair = (res && mod && mid && tok && name && vis)
                      ? py.Object_CallFunctionObjArgs(py.create, res, mod, mid, tok, name, vis, NULL) : NULL;
    PyObj *cls = pair ? py.Tuple_GetItem(pair, 0) : NULL;   /* borrowed */
    PyObj *obj = pair ? py.Tuple_GetItem(pair, 1) : NULL;
    sl->n_vars = -1;
    if (!cls || !obj) {
        report(ctx);
    } else {
        py.IncRef(cls); py.IncRef(obj);
        sl->cls = cls;
        sl->obj = obj;
        sl->log_queue = py.Object_GetAttrString(obj, "log_queue");
        if (!sl->log_queue) py.Err_Clear();
        if (read) read_types(sl);
        pf_table_bind(&sl->table, cls, obj);
        intern_names(sl);
    }
    PyObj *tmp[] = {pair, res, mod, mid, tok, name, vis};
    for (size_t i = 0; i < sizeof tmp / sizeof tmp[0]; i++) if (tmp[i]) py.DecRef(tmp[i]);
    if (py.Err_Occurred()) py.Err_Clear();
    return sl->obj != NULL;
}

void pf_slave_free_types(pf_slave *sl) {
    free(sl->types);
    sl->types = NULL;
    free(sl->counts);
    sl->counts = NULL;
    sl->has_arrays = 0;
    sl->n_vars = -1;
}

void pf_slave_release(pf_slave *sl) {
    PyObj **refs[4 + PF_N_SLAVE_NAMES + 2 * PF_N_TYPES] = {&sl->obj, &sl->log_queue, &sl->cls, &sl->strings};
    size_t n = 4;
    for (int i = 0; i < PF_N_SLAVE_NAMES; i++) refs[n++] = &sl->names[i];
    for (int id = 0; id < PF_N_TYPES; id++) refs[n++] = &sl->getters[id], refs[n++] = &sl->setters[id];
    int any = sl->table.a_values != NULL;
    for (size_t i = 0; i < n; i++) any |= *refs[i] != NULL;
    if (any && py_alive()) {
        int g = py.GILState_Ensure();
        for (size_t i = 0; i < n; i++) if (*refs[i]) py.DecRef(*refs[i]);
        pf_table_release(&sl->table, 1);
        py.GILState_Release(g);
    }
    /* after finalization the objects are gone with the interpreter: only forget them */
    pf_table_release(&sl->table, 0);
    for (size_t i = 0; i < n; i++) *refs[i] = NULL;
    pf_slave_free_types(sl);
}

void pf_slave_drain(pf_slave *sl, pf_log_sink sink, void *ctx) {
    if (!sl->log_queue) return;
    py_ssize n = py.List_Size(sl->log_queue);
    if (n <= 0) { if (py.Err_Occurred()) py.Err_Clear(); return; }
    for (py_ssize i = 0; i < n; i++) {
        PyObj *m = py.List_GetItem(sl->log_queue, i);   /* borrowed */
        PyObj *st = m ? py.Object_GetAttrString(m, "status") : NULL;
        PyObj *cat = m ? py.Object_GetAttrString(m, "category") : NULL;
        PyObj *msg = m ? py.Object_GetAttrString(m, "msg") : NULL;
        long status = st ? py.Long_AsLong(st) : (long)PF_ERROR;
        const char *c = (cat && cat != py.None_) ? py.Unicode_AsUTF8(cat) : NULL;
        PyObj *msg_str = msg ? py.Object_Str(msg) : NULL;
        const char *t = msg_str ? py.Unicode_AsUTF8(msg_str) : NULL;
        if (py.Err_Occurred()) py.Err_Clear();
        if (status < PF_OK || status > PF_FATAL) status = PF_ERROR;
        sink(ctx, (int)status, c, t ? t : "(unreadable log message)");
        if (st) py.DecRef(st);
        if (cat) py.DecRef(cat);
        if (msg) py.DecRef(msg);
        if (msg_str) py.DecRef(msg_str);
    }
    if (py.List_SetSlice(sl->log_queue, 0, n, NULL) != 0) py.Err_Clear();
}

void pf_describe_exception(char *out, size_t size) {
    PyObj *type = NULL, *value = NULL, *tb = NULL;
    py.Err_Fetch(&type, &value, &tb);
    PyObj *text = NULL;
    if (value && py.describe) text = py.Object_CallFunctionObjArgs(py.describe, value, NULL);
    if (!text && value) { py.Err_Clear(); text = py.Object_Str(value); }
    const char *t = text ? py.Unicode_AsUTF8(text) : NULL;
    if (!t) { py.Err_Clear(); t = type ? "an exception without a readable message" : "a failure without an exception"; }
    snprintf(out, size, "%s", t);
    if (text) py.DecRef(text);
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (tb) py.DecRef(tb);
}

PyObj *pf_vr_list(const unsigned vr[], size_t nvr) {
    PyObj *l = py.List_New((py_ssize)nvr);
    if (!l) return NULL;
    for (size_t i = 0; i < nvr; i++) {
        PyObj *x = py.Long_FromSize_t(vr[i]);
        if (!x) { py.DecRef(l); return NULL; }
        py.List_SetItem(l, (py_ssize)i, x);
    }
    return l;
}

int pf_slave_time(pf_slave *sl, double *t) {
    PyObj *name = sl->names[PF_TIME];
    PyObj *x = name ? py.Object_GetAttr(sl->obj, name) : NULL;
    double v = x ? py.Float_AsDouble(x) : 0.0;
    if (x) py.DecRef(x);
    if (py.Err_Occurred()) { py.Err_Clear(); return 0; }
    *t = v;
    return 1;
}

void pf_slave_variable_name(pf_slave *sl, unsigned vr, char *out, size_t size) {
    snprintf(out, size, "with value reference %u", vr);
    PyObj *meta = py.Object_GetAttrString(sl->cls, "_META");
    PyObj *ix = py.Long_FromLong((long)vr);
    PyObj *gi = py.Unicode_InternFromString("__getitem__");
    PyObj *m = (meta && ix && gi) ? py.Object_CallMethodObjArgs(meta, gi, ix, NULL) : NULL;
    PyObj *n = m ? py.Object_GetAttrString(m, "name") : NULL;
    const char *t = n ? py.Unicode_AsUTF8(n) : NULL;
    if (t) snprintf(out, size, "%s (value reference %u)", t, vr);
    PyObj *tmp[] = {meta, ix, gi, m, n};
    for (size_t i = 0; i < 5; i++) if (tmp[i]) py.DecRef(tmp[i]);
    if (py.Err_Occurred()) py.Err_Clear();
}
