/* The _scuttle CPython extension: the Scuttle C API wrapped one to one (docs/python_api.md). */
#define PY_SSIZE_T_CLEAN
#define Py_LIMITED_API 0x030B0000
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "scuttle/attributes.h"
#include "scuttle/base.h"
#include "scuttle/material.h"
#include "scuttle/model.h"
#include "scuttle/props.h"
#include "scuttle/skeleton.h"
#include "scuttle/world.h"

/* room for the longest message the core writes ("FILE:LINE:COL: key.path: message") */
#define ERR_LEN 1024

static PyObject *scuttle_error;
static PyTypeObject *skeleton_type;
static PyTypeObject *attributes_type;
static PyTypeObject *model_type;
static PyTypeObject *world_type;

/* ------------------------------------------------------------------------------------------ */
/* shared helpers                                                                             */
/* ------------------------------------------------------------------------------------------ */

/* raises ScuttleError with the core's message, or the status name when the core gave none */
static PyObject *raise_status(sc_status status, const char *err)
{
    PyErr_SetString(scuttle_error, (err && err[0]) ? err : sc_status_name(status));
    return NULL;
}

/* frees a heap-type instance and drops the reference it held on its type */
static void free_instance(PyObject *self)
{
    PyTypeObject *type = Py_TYPE(self);
    freefunc tp_free = (freefunc)PyType_GetSlot(type, Py_tp_free);
    tp_free(self);
    Py_DECREF(type);
}

/* reads exactly n numbers from a sequence into out; errors name the argument */
static int seq_to_doubles(PyObject *obj, const char *name, int n, double *out)
{
    PyObject *tuple = PySequence_Tuple(obj);
    if (!tuple) {
        PyErr_Format(PyExc_TypeError, "%s: expected a sequence of %d numbers", name, n);
        return -1;
    }
    if (PyTuple_Size(tuple) != n) {
        PyErr_Format(PyExc_ValueError, "%s: expected %d numbers, got %zd", name, n,
                     PyTuple_Size(tuple));
        Py_DECREF(tuple);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(PyTuple_GetItem(tuple, i));
        if (out[i] == -1.0 && PyErr_Occurred()) {
            PyErr_Format(PyExc_TypeError, "%s: item %d is not a number", name, i);
            Py_DECREF(tuple);
            return -1;
        }
    }
    Py_DECREF(tuple);
    return 0;
}

/* reads an optional 3-vector argument; NULL leaves *out unchanged */
static int arg_vec3(PyObject *obj, const char *name, sc_vec3 *out)
{
    double v[3];
    if (!obj)
        return 0;
    if (seq_to_doubles(obj, name, 3, v) < 0)
        return -1;
    out->x = v[0];
    out->y = v[1];
    out->z = v[2];
    return 0;
}

/* reads a 4-tuple (w, x, y, z) quaternion argument */
static int arg_quat(PyObject *obj, const char *name, sc_quat *out)
{
    double v[4];
    if (seq_to_doubles(obj, name, 4, v) < 0)
        return -1;
    out->w = v[0];
    out->x = v[1];
    out->y = v[2];
    out->z = v[3];
    return 0;
}

/* returns a 3-tuple of floats */
static PyObject *vec3_tuple(sc_vec3 v)
{
    return Py_BuildValue("(ddd)", v.x, v.y, v.z);
}

/* returns a 4-tuple (w, x, y, z) of floats */
static PyObject *quat_tuple(sc_quat q)
{
    return Py_BuildValue("(dddd)", q.w, q.x, q.y, q.z);
}

/* returns a list of n tuples of width floats read from values */
static PyObject *rows_list(const double *values, int n, int width)
{
    PyObject *list = PyList_New(n);
    if (!list)
        return NULL;
    for (int i = 0; i < n; i++) {
        const double *v = values + (size_t)i * width;
        PyObject *row = width == 4 ? Py_BuildValue("(dddd)", v[0], v[1], v[2], v[3])
                                   : Py_BuildValue("(ddd)", v[0], v[1], v[2]);
        if (!row) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SetItem(list, i, row);
    }
    return list;
}

/* returns a list of n ints */
static PyObject *ints_list(const int32_t *values, int n)
{
    PyObject *list = PyList_New(n);
    if (!list)
        return NULL;
    for (int i = 0; i < n; i++) {
        PyObject *item = PyLong_FromLong(values[i]);
        if (!item) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SetItem(list, i, item);
    }
    return list;
}

/* decodes a core string (UTF-8 from libxml2 or JSON) without ever failing on bad bytes */
static PyObject *str_from_core(const char *text)
{
    return PyUnicode_DecodeUTF8(text, (Py_ssize_t)strlen(text), "replace");
}

/* returns the UTF-8 text of a str without embedded NULs; errors name the argument */
static const char *str_utf8(PyObject *obj, const char *name)
{
    Py_ssize_t size;
    const char *text;
    if (!PyUnicode_Check(obj)) {
        PyErr_Format(PyExc_TypeError, "%s: expected a str", name);
        return NULL;
    }
    text = PyUnicode_AsUTF8AndSize(obj, &size);
    if (!text)
        return NULL;
    if ((size_t)size != strlen(text)) {
        PyErr_Format(PyExc_ValueError, "%s: embedded NUL character", name);
        return NULL;
    }
    return text;
}

/* element types a buffer argument may hold */
typedef enum elem_kind { ELEM_F64, ELEM_I32 } elem_kind;

/* returns the dtype name of an element kind for messages */
static const char *elem_name(elem_kind kind)
{
    return kind == ELEM_F64 ? "float64" : "int32";
}

/* checks a buffer's struct-module format against an element kind */
static int format_matches(const char *format, Py_ssize_t itemsize, elem_kind kind)
{
    if (!format)
        format = "B";
        /* native or standard byte order prefixes that mean "this machine's order" */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    if (*format == '@' || *format == '=' || *format == '>' || *format == '!')
        format++;
#else
    if (*format == '@' || *format == '=' || *format == '<')
        format++;
#endif
    if (format[0] == '\0' || format[1] != '\0')
        return 0;
    if (kind == ELEM_F64)
        return format[0] == 'd' && itemsize == 8;
    return (format[0] == 'i' || format[0] == 'l') && itemsize == 4;
}

/* acquires obj's C-contiguous buffer of kind elements, writable if asked; *count gets its size */
static int buffer_get(PyObject *obj, const char *name, elem_kind kind, int writable,
                      Py_buffer *view, Py_ssize_t *count)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        PyObject *type, *value, *traceback;
        PyErr_Fetch(&type, &value, &traceback);
        PyErr_NormalizeException(&type, &value, &traceback);
        PyErr_Format(PyExc_TypeError, "%s: expected a %sC-contiguous %s buffer (%S)", name,
                     writable ? "writable " : "", elem_name(kind), value ? value : Py_None);
        Py_XDECREF(type);
        Py_XDECREF(value);
        Py_XDECREF(traceback);
        return -1;
    }
    if (!format_matches(view->format, view->itemsize, kind)) {
        PyErr_Format(PyExc_TypeError, "%s: expected %s elements, got format '%s' of %zd bytes",
                     name, elem_name(kind), view->format ? view->format : "B", view->itemsize);
        PyBuffer_Release(view);
        return -1;
    }
    *count = view->len / view->itemsize;
    return 0;
}

/* acquires a buffer that must hold exactly expected elements; shape describes it ("F*L*3") */
static int buffer_get_exact(PyObject *obj, const char *name, elem_kind kind, int writable,
                            Py_ssize_t expected, const char *shape, Py_buffer *view)
{
    Py_ssize_t count;
    if (buffer_get(obj, name, kind, writable, view, &count) < 0)
        return -1;
    if (count != expected) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd %s values (%s), got %zd", name, expected,
                     elem_name(kind), shape, count);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* parses the axis names of a file convention; unknown names raise ValueError */
static int parse_axes(const char *up, const char *forward, sc_axis_def *out)
{
    if (sc_axis_parse(up, &out->file_up) != SC_OK) {
        PyErr_Format(PyExc_ValueError, "up: unknown axis '%s' (expected +X, -X, +Y, -Y, +Z or -Z)",
                     up);
        return -1;
    }
    if (sc_axis_parse(forward, &out->file_forward) != SC_OK) {
        PyErr_Format(PyExc_ValueError,
                     "forward: unknown axis '%s' (expected +X, -X, +Y, -Y, +Z or -Z)", forward);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* Skeleton                                                                                   */
/* ------------------------------------------------------------------------------------------ */

typedef struct SkeletonObject {
    PyObject ob_base;      /* PyObject_HEAD */
    sc_skeleton *skeleton; /* owned */
} SkeletonObject;

/* wraps a new skeleton, taking ownership (freed on failure) */
static PyObject *skeleton_wrap(sc_skeleton *skeleton)
{
    SkeletonObject *self = (SkeletonObject *)PyType_GenericAlloc(skeleton_type, 0);
    if (!self) {
        sc_skeleton_free(skeleton);
        return NULL;
    }
    self->skeleton = skeleton;
    return (PyObject *)self;
}

static void skeleton_dealloc(PyObject *self)
{
    sc_skeleton_free(((SkeletonObject *)self)->skeleton);
    free_instance(self);
}

static PyObject *skeleton_load(PyObject *cls, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"path", "up", "forward", NULL};
    PyObject *path = NULL;
    const char *up = "+Y", *forward = "-Z";
    sc_axis_def axes;
    sc_skeleton *skeleton = NULL;
    char err[ERR_LEN] = "";
    sc_status status;
    (void)cls;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O&|ss:load", kwlist, PyUnicode_FSConverter, &path,
                                     &up, &forward))
        return NULL;
    if (parse_axes(up, forward, &axes) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    status = sc_skeleton_load_xml(PyBytes_AsString(path), &axes, &skeleton, err, sizeof err);
    Py_DECREF(path);
    if (status != SC_OK)
        return raise_status(status, err);
    return skeleton_wrap(skeleton);
}

static PyObject *skeleton_from_arrays(PyObject *cls, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"names", "parents", "positions", "rotations", NULL};
    PyObject *names_obj, *parents_obj, *positions_obj, *rotations_obj;
    PyObject *names = NULL, *parents = NULL, *result = NULL;
    const char **name_ptrs = NULL;
    int *parent_ids = NULL;
    Py_buffer positions = {0}, rotations = {0};
    int have_positions = 0, have_rotations = 0;
    Py_ssize_t n;
    char shape[64];
    (void)cls;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOO:from_arrays", kwlist, &names_obj,
                                     &parents_obj, &positions_obj, &rotations_obj))
        return NULL;

    /* snapshot the sequences so the name pointers stay valid */
    names = PySequence_Tuple(names_obj);
    if (!names) {
        PyErr_SetString(PyExc_TypeError, "names: expected a sequence of str");
        goto done;
    }
    parents = PySequence_Tuple(parents_obj);
    if (!parents) {
        PyErr_SetString(PyExc_TypeError, "parents: expected a sequence of int");
        goto done;
    }
    n = PyTuple_Size(names);
    if (n > INT32_MAX / 4) {
        PyErr_SetString(PyExc_ValueError, "names: too many bones");
        goto done;
    }
    if (PyTuple_Size(parents) != n) {
        PyErr_Format(PyExc_ValueError, "parents: expected %zd entries (one per name), got %zd", n,
                     PyTuple_Size(parents));
        goto done;
    }
    name_ptrs = PyMem_Calloc(n > 0 ? (size_t)n : 1, sizeof *name_ptrs);
    parent_ids = PyMem_Calloc(n > 0 ? (size_t)n : 1, sizeof *parent_ids);
    if (!name_ptrs || !parent_ids) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        int overflow = 0;
        long parent;
        name_ptrs[i] = str_utf8(PyTuple_GetItem(names, i), "names");
        if (!name_ptrs[i])
            goto done;
        parent = PyLong_AsLongAndOverflow(PyTuple_GetItem(parents, i), &overflow);
        if (parent == -1 && PyErr_Occurred()) {
            PyErr_Format(PyExc_TypeError, "parents: item %zd is not an int", i);
            goto done;
        }
        if (overflow || parent < INT32_MIN || parent > INT32_MAX) {
            PyErr_Format(PyExc_ValueError, "parents: item %zd is out of range", i);
            goto done;
        }
        parent_ids[i] = (int)parent;
    }

    /* the rest pose arrays */
    snprintf(shape, sizeof shape, "%zd*3", n);
    if (buffer_get_exact(positions_obj, "positions", ELEM_F64, 0, n * 3, shape, &positions) < 0)
        goto done;
    have_positions = 1;
    snprintf(shape, sizeof shape, "%zd*4", n);
    if (buffer_get_exact(rotations_obj, "rotations", ELEM_F64, 0, n * 4, shape, &rotations) < 0)
        goto done;
    have_rotations = 1;

    {
        sc_skeleton *skeleton = NULL;
        char err[ERR_LEN] = "";
        sc_status status = sc_skeleton_from_arrays((int)n, name_ptrs, parent_ids, positions.buf,
                                                   rotations.buf, &skeleton, err, sizeof err);
        if (status != SC_OK)
            raise_status(status, err);
        else
            result = skeleton_wrap(skeleton);
    }

done:
    if (have_positions)
        PyBuffer_Release(&positions);
    if (have_rotations)
        PyBuffer_Release(&rotations);
    PyMem_Free(name_ptrs);
    PyMem_Free(parent_ids);
    Py_XDECREF(names);
    Py_XDECREF(parents);
    return result;
}

static PyObject *skeleton_save(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"path", "up", "forward", NULL};
    PyObject *path = NULL;
    const char *up = "+Y", *forward = "-Z";
    sc_axis_def axes;
    char err[ERR_LEN] = "";
    sc_status status;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O&|ss:save", kwlist, PyUnicode_FSConverter, &path,
                                     &up, &forward))
        return NULL;
    if (parse_axes(up, forward, &axes) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    status = sc_skeleton_save_xml(((SkeletonObject *)self)->skeleton, PyBytes_AsString(path), &axes,
                                  err, sizeof err);
    Py_DECREF(path);
    if (status != SC_OK)
        return raise_status(status, err);
    Py_RETURN_NONE;
}

static PyObject *skeleton_find(PyObject *self, PyObject *name)
{
    const char *text = str_utf8(name, "name");
    if (!text)
        return NULL;
    return PyLong_FromLong(sc_skeleton_find(((SkeletonObject *)self)->skeleton, text));
}

static PyObject *skeleton_repr(PyObject *self)
{
    return PyUnicode_FromFormat("<_scuttle.Skeleton with %d bones>",
                                ((SkeletonObject *)self)->skeleton->bone_count);
}

static PyObject *skeleton_get_bone_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(((SkeletonObject *)self)->skeleton->bone_count);
}

static PyObject *skeleton_get_animation_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(((SkeletonObject *)self)->skeleton->animation_count);
}

/* which per-bone field a list property returns */
enum bone_field { FIELD_NAME, FIELD_PARENT, FIELD_ID, FIELD_POSITION, FIELD_ROTATION, FIELD_SCALE };

/* builds one per-bone list property; closure carries the enum bone_field */
static PyObject *skeleton_get_bone_list(PyObject *self, void *closure)
{
    const sc_skeleton *skeleton = ((SkeletonObject *)self)->skeleton;
    enum bone_field field = (enum bone_field)(intptr_t)closure;
    PyObject *list = PyList_New(skeleton->bone_count);
    if (!list)
        return NULL;
    for (int i = 0; i < skeleton->bone_count; i++) {
        const sc_bone *bone = &skeleton->bones[i];
        PyObject *item = NULL;
        switch (field) {
        case FIELD_NAME:
            item = str_from_core(bone->name);
            break;
        case FIELD_PARENT:
            item = PyLong_FromLong(bone->parent);
            break;
        case FIELD_ID:
            item = PyLong_FromLong(bone->id);
            break;
        case FIELD_POSITION:
            item = vec3_tuple(bone->position);
            break;
        case FIELD_ROTATION:
            item = quat_tuple(bone->rotation);
            break;
        case FIELD_SCALE:
            item = vec3_tuple(bone->scale);
            break;
        }
        if (!item) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SetItem(list, i, item);
    }
    return list;
}

static PyMethodDef skeleton_methods[] = {
    {"load", (PyCFunction)(void (*)(void))skeleton_load, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "load(path, up='+Y', forward='-Z') -> Skeleton: reads an OGRE .skeleton.xml file into the "
     "core's Z-up frame."},
    {"from_arrays", (PyCFunction)(void (*)(void))skeleton_from_arrays,
     METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "from_arrays(names, parents, positions, rotations) -> Skeleton: builds a Z-up skeleton from "
     "bone names, parent indices (-1 for a root), n*3 float64 positions and n*4 float64 wxyz "
     "rotations."},
    {"save", (PyCFunction)(void (*)(void))skeleton_save, METH_VARARGS | METH_KEYWORDS,
     "save(path, up='+Y', forward='-Z'): writes the skeleton as OGRE XML in the given file "
     "convention."},
    {"find", skeleton_find, METH_O,
     "find(name) -> int: returns the index of the bone with this name, or -1."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef skeleton_getset[] = {
    {"bone_count", skeleton_get_bone_count, NULL, "Number of bones.", NULL},
    {"animation_count", skeleton_get_animation_count, NULL,
     "Number of animations present in the file (read past, not kept).", NULL},
    {"names", skeleton_get_bone_list, NULL, "Bone names in file order.", (void *)FIELD_NAME},
    {"parents", skeleton_get_bone_list, NULL, "Parent index of every bone, -1 for a root.",
     (void *)FIELD_PARENT},
    {"ids", skeleton_get_bone_list, NULL, "The file's id of every bone.", (void *)FIELD_ID},
    {"positions", skeleton_get_bone_list, NULL,
     "Rest position of every bone relative to its parent, 3-tuples in metres (Z up).",
     (void *)FIELD_POSITION},
    {"rotations", skeleton_get_bone_list, NULL,
     "Rest rotation of every bone relative to its parent, (w, x, y, z) tuples.",
     (void *)FIELD_ROTATION},
    {"scales", skeleton_get_bone_list, NULL, "Rest scale of every bone, 3-tuples.",
     (void *)FIELD_SCALE},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyType_Slot skeleton_slots[] = {
    {Py_tp_doc, "An immutable skeleton: bones with rest transforms in the core's Z-up frame."},
    {Py_tp_dealloc, skeleton_dealloc},
    {Py_tp_repr, skeleton_repr},
    {Py_tp_methods, skeleton_methods},
    {Py_tp_getset, skeleton_getset},
    {0, NULL},
};

static PyType_Spec skeleton_spec = {
    "_scuttle.Skeleton",
    sizeof(SkeletonObject),
    0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_DISALLOW_INSTANTIATION | Py_TPFLAGS_IMMUTABLETYPE,
    skeleton_slots,
};

/* ------------------------------------------------------------------------------------------ */
/* Attributes                                                                                 */
/* ------------------------------------------------------------------------------------------ */

typedef struct AttributesObject {
    PyObject ob_base; /* PyObject_HEAD */
    sc_attributes attributes;
} AttributesObject;

/* wraps a copy of attributes */
static PyObject *attributes_wrap(const sc_attributes *attributes)
{
    AttributesObject *self = (AttributesObject *)PyType_GenericAlloc(attributes_type, 0);
    if (!self)
        return NULL;
    self->attributes = *attributes;
    return (PyObject *)self;
}

static void attributes_dealloc(PyObject *self)
{
    free_instance(self);
}

static PyObject *attributes_load(PyObject *cls, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"path", NULL};
    PyObject *path = NULL;
    sc_attributes attributes;
    char err[ERR_LEN] = "";
    sc_status status;
    (void)cls;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O&:load", kwlist, PyUnicode_FSConverter, &path))
        return NULL;
    status = sc_attributes_load_json(PyBytes_AsString(path), &attributes, err, sizeof err);
    Py_DECREF(path);
    if (status != SC_OK)
        return raise_status(status, err);
    return attributes_wrap(&attributes);
}

static PyObject *attributes_parse(PyObject *cls, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"text", "source_name", NULL};
    PyObject *text_obj;
    const char *source_name = "<string>";
    const char *text;
    Py_ssize_t size;
    sc_attributes attributes;
    char err[ERR_LEN] = "";
    sc_status status;
    (void)cls;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "U|s:parse", kwlist, &text_obj, &source_name))
        return NULL;
    text = PyUnicode_AsUTF8AndSize(text_obj, &size);
    if (!text)
        return NULL;
    status =
        sc_attributes_parse_json(text, (size_t)size, source_name, &attributes, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    return attributes_wrap(&attributes);
}

static PyObject *attributes_default(PyObject *cls, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"leg_count", NULL};
    int leg_count;
    sc_attributes attributes;
    char err[ERR_LEN] = "";
    sc_status status;
    (void)cls;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "i:default", kwlist, &leg_count))
        return NULL;
    status = sc_attributes_default(leg_count, &attributes, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    return attributes_wrap(&attributes);
}

/* sets dict[key] = value, stealing value; returns -1 (value dropped) on failure */
static int dict_steal(PyObject *dict, const char *key, PyObject *value)
{
    int rc;
    if (!value)
        return -1;
    rc = PyDict_SetItemString(dict, key, value);
    Py_DECREF(value);
    return rc;
}

/* the preset JSON of one joint: {"axis": [x, y, z], "limits": [min, max], "stiffness": s} */
static PyObject *joint_attr_dict(const sc_joint_attr *joint)
{
    return Py_BuildValue("{s:[ddd],s:[dd],s:d}", "axis", joint->axis.x, joint->axis.y,
                         joint->axis.z, "limits", joint->limit_min, joint->limit_max, "stiffness",
                         joint->stiffness);
}

/* the preset JSON of one leg with every value spelled out: MaxStride, MaxHeight, joints */
static PyObject *leg_attr_dict(const sc_leg_attr *leg)
{
    PyObject *dict, *joints = PyDict_New();
    if (!joints)
        return NULL;
    for (int j = 0; j < leg->joint_count && j < SC_MAX_LEG_JOINTS; j++) {
        if (dict_steal(joints, leg->joints[j].segment, joint_attr_dict(&leg->joints[j])) < 0) {
            Py_DECREF(joints);
            return NULL;
        }
    }
    dict = Py_BuildValue("{s:d,s:d,s:N}", "MaxStride", leg->max_stride, "MaxHeight",
                         leg->max_height, "joints", joints);
    return dict;
}

static PyObject *attributes_to_dict(PyObject *self, PyObject *unused)
{
    const sc_attributes *a = &((AttributesObject *)self)->attributes;
    PyObject *per_leg = PyDict_New();
    (void)unused;
    if (!per_leg)
        return NULL;
    /* fully expanded: no leg_defaults, every leg under per_leg with all of its values */
    for (int i = 0; i < a->leg_count && i < SC_MAX_LEGS; i++) {
        if (dict_steal(per_leg, a->legs[i].name, leg_attr_dict(&a->legs[i])) < 0) {
            Py_DECREF(per_leg);
            return NULL;
        }
    }
    /* key names of presets/huntsman.json and csrc/src/attributes.c (paper §5.1 spelling) */
    return Py_BuildValue("{s:N,s:i,s:s,s:d,s:d,s:d,s:d,s:d,s:d,s:d,s:N}", "species",
                         str_from_core(a->species), "legs", a->leg_count, "gait",
                         sc_gait_name(a->gait), "MaxSpeed", a->max_speed, "initElev", a->init_elev,
                         "initDuration", a->init_duration, "initOrientSens", a->init_orient_sens,
                         "initOrientBias", a->init_orient_bias, "orientDamping", a->orient_damping,
                         "mass", a->body_mass, "per_leg", per_leg);
}

static PyObject *attributes_repr(PyObject *self)
{
    const sc_attributes *a = &((AttributesObject *)self)->attributes;
    PyObject *species = str_from_core(a->species), *repr;
    if (!species)
        return NULL;
    repr = PyUnicode_FromFormat("<_scuttle.Attributes %R, %d legs, %s>", species, a->leg_count,
                                sc_gait_name(a->gait));
    Py_DECREF(species);
    return repr;
}

static PyObject *attributes_get_species(PyObject *self, void *closure)
{
    (void)closure;
    return str_from_core(((AttributesObject *)self)->attributes.species);
}

static PyObject *attributes_get_leg_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(((AttributesObject *)self)->attributes.leg_count);
}

static PyObject *attributes_get_gait(PyObject *self, void *closure)
{
    (void)closure;
    return PyUnicode_FromString(sc_gait_name(((AttributesObject *)self)->attributes.gait));
}

static PyMethodDef attributes_methods[] = {
    {"load", (PyCFunction)(void (*)(void))attributes_load,
     METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "load(path) -> Attributes: reads and validates a JSON preset file."},
    {"parse", (PyCFunction)(void (*)(void))attributes_parse,
     METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "parse(text, source_name='<string>') -> Attributes: parses and validates a JSON preset held "
     "in a str."},
    {"default", (PyCFunction)(void (*)(void))attributes_default,
     METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "default(leg_count) -> Attributes: returns the core's defaults for 6 or 8 legs."},
    {"to_dict", attributes_to_dict, METH_NOARGS,
     "to_dict() -> dict: returns the attributes in the preset JSON schema with every value "
     "spelled out."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef attributes_getset[] = {
    {"species", attributes_get_species, NULL, "Species name.", NULL},
    {"leg_count", attributes_get_leg_count, NULL, "Number of legs (6 or 8).", NULL},
    {"gait", attributes_get_gait, NULL, "Gait name: tripod, ripple, tetrapod or wave.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyType_Slot attributes_slots[] = {
    {Py_tp_doc, "Immutable per-species locomotion parameters read from a JSON preset."},
    {Py_tp_dealloc, attributes_dealloc},
    {Py_tp_repr, attributes_repr},
    {Py_tp_methods, attributes_methods},
    {Py_tp_getset, attributes_getset},
    {0, NULL},
};

static PyType_Spec attributes_spec = {
    "_scuttle.Attributes",
    sizeof(AttributesObject),
    0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_DISALLOW_INSTANTIATION | Py_TPFLAGS_IMMUTABLETYPE,
    attributes_slots,
};

/* ------------------------------------------------------------------------------------------ */
/* Model                                                                                      */
/* ------------------------------------------------------------------------------------------ */

typedef struct ModelObject {
    PyObject ob_base; /* PyObject_HEAD */
    sc_model *model;  /* owned; the core copied skeleton and attributes into it */
} ModelObject;

static PyObject *model_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"skeleton", "attributes", "forward", "up", "leg_roots", NULL};
    PyObject *skeleton, *attributes, *forward = Py_None, *up = Py_None, *leg_roots = Py_None;
    PyObject *roots = NULL;
    ModelObject *self;
    sc_model_def def = sc_default_model_def();
    sc_model *model = NULL;
    char err[ERR_LEN] = "";
    sc_status status;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O!O!|OOO:Model", kwlist, skeleton_type, &skeleton,
                                     attributes_type, &attributes, &forward, &up, &leg_roots))
        return NULL;
    if (forward != Py_None && arg_vec3(forward, "forward", &def.forward) < 0)
        return NULL;
    if (up != Py_None && arg_vec3(up, "up", &def.up) < 0)
        return NULL;
    if (leg_roots != Py_None) {
        /* the tuple keeps the names' UTF-8 alive through the compile */
        roots = PySequence_Tuple(leg_roots);
        if (!roots) {
            PyErr_SetString(PyExc_TypeError, "leg_roots: expected a sequence of bone names");
            return NULL;
        }
        if (PyTuple_Size(roots) > SC_MAX_LEGS) {
            PyErr_Format(PyExc_ValueError, "leg_roots: at most %d names, got %zd", SC_MAX_LEGS,
                         PyTuple_Size(roots));
            Py_DECREF(roots);
            return NULL;
        }
        for (Py_ssize_t i = 0; i < PyTuple_Size(roots); i++) {
            def.leg_roots[i] = str_utf8(PyTuple_GetItem(roots, i), "leg_roots");
            if (!def.leg_roots[i]) {
                Py_DECREF(roots);
                return NULL;
            }
        }
    }
    status = sc_model_compile(((SkeletonObject *)skeleton)->skeleton,
                              &((AttributesObject *)attributes)->attributes, &def, &model, err,
                              sizeof err);
    Py_XDECREF(roots);
    if (status != SC_OK)
        return raise_status(status, err);
    self = (ModelObject *)PyType_GenericAlloc(type, 0);
    if (!self) {
        sc_model_free(model);
        return NULL;
    }
    self->model = model;
    return (PyObject *)self;
}

static void model_dealloc(PyObject *self)
{
    sc_model_free(((ModelObject *)self)->model);
    free_instance(self);
}

static PyObject *model_repr(PyObject *self)
{
    const sc_model *model = ((ModelObject *)self)->model;
    return PyUnicode_FromFormat("<_scuttle.Model with %d bones, %d legs>",
                                sc_model_bone_count(model), sc_model_leg_count(model));
}

/* checks a leg index against the model; raises IndexError */
static int check_leg(const sc_model *model, int leg)
{
    if (leg < 0 || leg >= sc_model_leg_count(model)) {
        PyErr_Format(PyExc_IndexError, "leg %d out of range (the model has %d legs)", leg,
                     sc_model_leg_count(model));
        return -1;
    }
    return 0;
}

static PyObject *model_leg_info(PyObject *self, PyObject *args)
{
    const sc_model *model = ((ModelObject *)self)->model;
    sc_leg_info info;
    sc_status status;
    PyObject *bones, *result;
    int leg;
    if (!PyArg_ParseTuple(args, "i:leg_info", &leg))
        return NULL;
    if (check_leg(model, leg) < 0)
        return NULL;
    status = sc_model_leg_info(model, leg, &info);
    if (status != SC_OK)
        return raise_status(status, NULL);
    bones = PyList_New(info.joint_count + 1);
    if (!bones)
        return NULL;
    for (int i = 0; i <= info.joint_count && i <= SC_MAX_LEG_JOINTS; i++) {
        PyObject *bone = PyLong_FromLong(info.bones[i]);
        if (!bone) {
            Py_DECREF(bones);
            return NULL;
        }
        PyList_SetItem(bones, i, bone);
    }
    result = Py_BuildValue("{s:N,s:i,s:N,s:d,s:N}", "name", str_from_core(info.name), "joint_count",
                           info.joint_count, "bones", bones, "length", info.length, "rest_foot",
                           vec3_tuple(info.rest_foot));
    return result;
}

static PyObject *model_joint_info(PyObject *self, PyObject *args)
{
    const sc_model *model = ((ModelObject *)self)->model;
    sc_leg_info leg_info;
    sc_joint_info info;
    sc_status status;
    int leg, joint;
    if (!PyArg_ParseTuple(args, "ii:joint_info", &leg, &joint))
        return NULL;
    if (check_leg(model, leg) < 0)
        return NULL;
    status = sc_model_leg_info(model, leg, &leg_info);
    if (status != SC_OK)
        return raise_status(status, NULL);
    if (joint < 0 || joint >= leg_info.joint_count) {
        PyErr_Format(PyExc_IndexError, "joint %d out of range (leg %d has %d joints)", joint, leg,
                     leg_info.joint_count);
        return NULL;
    }
    status = sc_model_joint_info(model, leg, joint, &info);
    if (status != SC_OK)
        return raise_status(status, NULL);
    return Py_BuildValue("{s:i,s:N,s:d,s:d,s:d,s:d}", "bone", info.bone, "axis",
                         vec3_tuple(info.axis), "rest_deg", info.rest_deg, "min_deg", info.min_deg,
                         "max_deg", info.max_deg, "stiffness", info.stiffness);
}

static PyObject *model_body_frame(PyObject *self, PyObject *unused)
{
    sc_body_frame frame = sc_model_body_frame(((ModelObject *)self)->model);
    (void)unused;
    return Py_BuildValue("{s:N,s:N,s:N,s:N}", "origin", vec3_tuple(frame.origin), "forward",
                         vec3_tuple(frame.forward), "left", vec3_tuple(frame.left), "up",
                         vec3_tuple(frame.up));
}

static PyObject *model_body_hull(PyObject *self, PyObject *unused)
{
    double c[24];
    PyObject *corners = PyTuple_New(8);
    (void)unused;
    if (!corners)
        return NULL;
    sc_model_body_hull(((ModelObject *)self)->model, c);
    for (int k = 0; k < 8; k++) {
        PyObject *corner = Py_BuildValue("(ddd)", c[3 * k], c[3 * k + 1], c[3 * k + 2]);
        if (!corner) {
            Py_DECREF(corners);
            return NULL;
        }
        PyTuple_SetItem(corners, k, corner);
    }
    return corners;
}

static PyObject *model_forward_kinematics(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"root_position",  "root_rotation", "scale",
                             "bone_rotations", "out_positions", NULL};
    const sc_model *model = ((ModelObject *)self)->model;
    PyObject *position_obj, *rotation_obj, *bone_rotations_obj, *out_obj;
    sc_vec3 position;
    sc_quat rotation;
    double scale;
    Py_buffer bone_rotations, out_positions;
    Py_ssize_t bones = sc_model_bone_count(model);
    char shape[64];
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOdOO:forward_kinematics", kwlist, &position_obj,
                                     &rotation_obj, &scale, &bone_rotations_obj, &out_obj))
        return NULL;
    if (arg_vec3(position_obj, "root_position", &position) < 0 ||
        arg_quat(rotation_obj, "root_rotation", &rotation) < 0)
        return NULL;
    snprintf(shape, sizeof shape, "B*4 with B = %zd", bones);
    if (buffer_get_exact(bone_rotations_obj, "bone_rotations", ELEM_F64, 0, bones * 4, shape,
                         &bone_rotations) < 0)
        return NULL;
    snprintf(shape, sizeof shape, "B*3 with B = %zd", bones);
    if (buffer_get_exact(out_obj, "out_positions", ELEM_F64, 1, bones * 3, shape, &out_positions) <
        0) {
        PyBuffer_Release(&bone_rotations);
        return NULL;
    }
    Py_BEGIN_ALLOW_THREADS;
    sc_model_forward_kinematics(model, &position, &rotation, scale, bone_rotations.buf,
                                out_positions.buf);
    Py_END_ALLOW_THREADS;
    PyBuffer_Release(&bone_rotations);
    PyBuffer_Release(&out_positions);
    Py_RETURN_NONE;
}

static PyObject *model_get_bone_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(sc_model_bone_count(((ModelObject *)self)->model));
}

static PyObject *model_get_leg_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(sc_model_leg_count(((ModelObject *)self)->model));
}

static PyObject *model_get_root_bone(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(sc_model_root_bone(((ModelObject *)self)->model));
}

static PyObject *model_get_leg_detection(PyObject *self, void *closure)
{
    (void)closure;
    switch (sc_model_leg_detection(((ModelObject *)self)->model)) {
    case SC_DETECT_EXPLICIT:
        return PyUnicode_FromString("explicit");
    case SC_DETECT_NAMING:
        return PyUnicode_FromString("naming");
    case SC_DETECT_GEOMETRY:
        return PyUnicode_FromString("geometry");
    }
    return PyUnicode_FromString("unknown");
}

static PyMethodDef model_methods[] = {
    {"leg_info", model_leg_info, METH_VARARGS,
     "leg_info(leg) -> dict(name, joint_count, bones, length, rest_foot): describes a compiled "
     "leg (ordered L1..Ln, R1..Rn)."},
    {"joint_info", model_joint_info, METH_VARARGS,
     "joint_info(leg, joint) -> dict(bone, axis, rest_deg, min_deg, max_deg, stiffness): "
     "describes one hinge joint of a leg."},
    {"body_frame", model_body_frame, METH_NOARGS,
     "body_frame() -> dict(origin, forward, left, up): returns the body frame in the skeleton "
     "frame."},
    {"body_hull", model_body_hull, METH_NOARGS,
     "body_hull() -> 8 (x, y, z) corners of the body's collision box in the root bone's frame at "
     "scale 1 (x fastest): in world, root_position + root_rotation * (scale * corner)."},
    {"forward_kinematics", (PyCFunction)(void (*)(void))model_forward_kinematics,
     METH_VARARGS | METH_KEYWORDS,
     "forward_kinematics(root_position, root_rotation, scale, bone_rotations, out_positions): "
     "writes every bone's world position (B*3 float64) from B*4 float64 local rotations relative "
     "to rest."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef model_getset[] = {
    {"bone_count", model_get_bone_count, NULL, "Number of bones (the skeleton's).", NULL},
    {"leg_count", model_get_leg_count, NULL, "Number of legs (6 or 8).", NULL},
    {"root_bone", model_get_root_bone, NULL, "Index of the root bone that carries the body.", NULL},
    {"leg_detection", model_get_leg_detection, NULL,
     "How the legs were found: 'explicit', 'naming' or 'geometry'.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyType_Slot model_slots[] = {
    {Py_tp_doc, "Model(skeleton, attributes, forward=None, up=None, leg_roots=None): an immutable "
                "creature model compiled from a skeleton and its attributes."},
    {Py_tp_new, model_new},
    {Py_tp_dealloc, model_dealloc},
    {Py_tp_repr, model_repr},
    {Py_tp_methods, model_methods},
    {Py_tp_getset, model_getset},
    {0, NULL},
};

static PyType_Spec model_spec = {
    "_scuttle.Model", sizeof(ModelObject), 0, Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
    model_slots,
};

/* ------------------------------------------------------------------------------------------ */
/* World                                                                                      */
/* ------------------------------------------------------------------------------------------ */

typedef struct WorldObject {
    PyObject ob_base;      /* PyObject_HEAD */
    sc_world *world;       /* owned */
    PyObject *models;      /* list: models[id] is creature id's Model, borrowed by C */
    sc_steering *steering; /* last steering set per creature (for run's goals) */
    int steering_capacity;
    int busy; /* set while a call runs without the GIL */
} WorldObject;

static PyObject *world_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"gravity",   "substeps",       "max_creatures",
                             "max_props", "prop_tolerance", NULL};
    sc_world_def def = sc_default_world_def();
    PyObject *gravity = NULL;
    WorldObject *self;
    char err[ERR_LEN] = "";
    sc_status status;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "|Oiiid:World", kwlist, &gravity, &def.substeps,
                                     &def.max_creatures, &def.max_props, &def.prop_tolerance))
        return NULL;
    if (arg_vec3(gravity, "gravity", &def.gravity) < 0)
        return NULL;
    self = (WorldObject *)PyType_GenericAlloc(type, 0);
    if (!self)
        return NULL;
    self->models = PyList_New(0);
    if (!self->models) {
        Py_DECREF(self);
        return NULL;
    }
    status = sc_world_create(&def, &self->world, err, sizeof err);
    if (status != SC_OK) {
        Py_DECREF(self);
        return raise_status(status, err);
    }
    return (PyObject *)self;
}

static void world_dealloc(PyObject *self)
{
    WorldObject *w = (WorldObject *)self;
    /* the world goes first: it borrows the models */
    sc_world_free(w->world);
    PyMem_Free(w->steering);
    Py_XDECREF(w->models);
    free_instance(self);
}

/* refuses a call while another thread runs this world without the GIL */
static int world_check_idle(WorldObject *w)
{
    if (w->busy) {
        PyErr_SetString(PyExc_RuntimeError, "World is in use by another thread");
        return -1;
    }
    return 0;
}

/* checks a creature id; raises IndexError */
static int world_check_id(WorldObject *w, int id)
{
    int count = (int)PyList_Size(w->models);
    if (id < 0 || id >= count) {
        PyErr_Format(PyExc_IndexError, "creature id %d out of range (the world has %d creatures)",
                     id, count);
        return -1;
    }
    return 0;
}

/* returns the model of creature id (the id must be valid) */
static const sc_model *world_model(WorldObject *w, int id)
{
    return ((ModelObject *)PyList_GetItem(w->models, id))->model;
}

static PyObject *world_add_mesh(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"positions", "triangles", NULL};
    WorldObject *w = (WorldObject *)self;
    PyObject *positions_obj, *triangles_obj;
    Py_buffer positions, triangles;
    Py_ssize_t position_count, triangle_count;
    char err[ERR_LEN] = "";
    sc_status status;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OO:add_mesh", kwlist, &positions_obj,
                                     &triangles_obj))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    if (buffer_get(positions_obj, "positions", ELEM_F64, 0, &positions, &position_count) < 0)
        return NULL;
    if (buffer_get(triangles_obj, "triangles", ELEM_I32, 0, &triangles, &triangle_count) < 0) {
        PyBuffer_Release(&positions);
        return NULL;
    }
    if (position_count % 3 != 0 || position_count / 3 > INT32_MAX) {
        PyErr_Format(PyExc_ValueError, "positions: expected V*3 float64 values, got %zd",
                     position_count);
        goto fail;
    }
    if (triangle_count % 3 != 0 || triangle_count / 3 > INT32_MAX) {
        PyErr_Format(PyExc_ValueError, "triangles: expected T*3 int32 values, got %zd",
                     triangle_count);
        goto fail;
    }
    w->busy = 1;
    Py_BEGIN_ALLOW_THREADS;
    status = sc_world_add_mesh(w->world, positions.buf, (int)(position_count / 3), triangles.buf,
                               (int)(triangle_count / 3), err, sizeof err);
    Py_END_ALLOW_THREADS;
    w->busy = 0;
    PyBuffer_Release(&positions);
    PyBuffer_Release(&triangles);
    if (status != SC_OK)
        return raise_status(status, err);
    Py_RETURN_NONE;
fail:
    PyBuffer_Release(&positions);
    PyBuffer_Release(&triangles);
    return NULL;
}

static PyObject *world_commit(PyObject *self, PyObject *unused)
{
    WorldObject *w = (WorldObject *)self;
    char err[ERR_LEN] = "";
    sc_status status;
    (void)unused;
    if (world_check_idle(w) < 0)
        return NULL;
    w->busy = 1;
    Py_BEGIN_ALLOW_THREADS;
    status = sc_world_commit(w->world, err, sizeof err);
    Py_END_ALLOW_THREADS;
    w->busy = 0;
    if (status != SC_OK)
        return raise_status(status, err);
    Py_RETURN_NONE;
}

static PyObject *world_add_creature(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"model", "position",    "heading",           "scale",
                             "seed",  "orient_mode", "orient_swing_rate", NULL};
    WorldObject *w = (WorldObject *)self;
    sc_creature_def def = sc_default_creature_def();
    PyObject *model, *position = NULL, *seed = NULL;
    const char *orient_mode = "feet";
    char err[ERR_LEN] = "";
    sc_status status;
    int id = -1;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O!|OddOsd:add_creature", kwlist, model_type,
                                     &model, &position, &def.heading_deg, &def.scale, &seed,
                                     &orient_mode, &def.orient_swing_rate))
        return NULL;
    if (world_check_idle(w) < 0 || arg_vec3(position, "position", &def.position) < 0)
        return NULL;
    if (strcmp(orient_mode, "feet") == 0) {
        def.orient_mode = SC_ORIENT_FEET;
    } else if (strcmp(orient_mode, "raycast") == 0) {
        def.orient_mode = SC_ORIENT_RAYCAST;
    } else {
        PyErr_Format(PyExc_ValueError, "orient_mode: expected 'feet' or 'raycast', got '%s'",
                     orient_mode);
        return NULL;
    }
    if (seed) {
        unsigned long long value = PyLong_AsUnsignedLongLong(seed);
        if (value == (unsigned long long)-1 && PyErr_Occurred()) {
            PyErr_SetString(PyExc_ValueError, "seed: expected an int in 0..2**64-1");
            return NULL;
        }
        def.seed = (uint64_t)value;
    }
    /* make room for the new creature's steering record first, so success cannot fail later */
    if (PyList_Size(w->models) >= w->steering_capacity) {
        int capacity = w->steering_capacity ? 2 * w->steering_capacity : 16;
        sc_steering *grown = PyMem_Realloc(w->steering, (size_t)capacity * sizeof *grown);
        if (!grown)
            return PyErr_NoMemory();
        w->steering = grown;
        w->steering_capacity = capacity;
    }
    status =
        sc_world_add_creature(w->world, ((ModelObject *)model)->model, &def, &id, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    if (id != (int)PyList_Size(w->models)) {
        PyErr_Format(PyExc_RuntimeError, "core returned creature id %d, expected %zd", id,
                     PyList_Size(w->models));
        return NULL;
    }
    /* the C world borrows the model: keep it alive as long as the world */
    if (PyList_Append(w->models, model) < 0)
        return NULL;
    memset(&w->steering[id], 0, sizeof w->steering[id]);
    w->steering[id].mode = SC_STEER_IDLE;
    return PyLong_FromLong(id);
}

static PyObject *world_set_steering(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"id", "mode", "velocity", "goal", "speed", "arrive_radius", NULL};
    WorldObject *w = (WorldObject *)self;
    sc_steering steering = {0};
    const char *mode = "idle";
    PyObject *velocity = NULL, *goal = NULL;
    char err[ERR_LEN] = "";
    sc_status status;
    int id;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "i|sOOdd:set_steering", kwlist, &id, &mode,
                                     &velocity, &goal, &steering.speed, &steering.arrive_radius))
        return NULL;
    if (world_check_idle(w) < 0 || world_check_id(w, id) < 0)
        return NULL;
    if (strcmp(mode, "idle") == 0) {
        steering.mode = SC_STEER_IDLE;
    } else if (strcmp(mode, "velocity") == 0) {
        steering.mode = SC_STEER_VELOCITY;
    } else if (strcmp(mode, "goal") == 0) {
        steering.mode = SC_STEER_GOAL;
    } else {
        PyErr_Format(PyExc_ValueError,
                     "mode: unknown steering mode '%s' (expected 'idle', 'velocity' or 'goal')",
                     mode);
        return NULL;
    }
    if (arg_vec3(velocity, "velocity", &steering.velocity) < 0 ||
        arg_vec3(goal, "goal", &steering.goal) < 0)
        return NULL;
    status = sc_world_set_steering(w->world, id, &steering, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    w->steering[id] = steering;
    Py_RETURN_NONE;
}

static PyObject *world_step(PyObject *self, PyObject *args)
{
    WorldObject *w = (WorldObject *)self;
    char err[ERR_LEN] = "";
    sc_status status;
    double dt;
    if (!PyArg_ParseTuple(args, "d:step", &dt))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    w->busy = 1;
    Py_BEGIN_ALLOW_THREADS;
    status = sc_world_step(w->world, dt, err, sizeof err);
    Py_END_ALLOW_THREADS;
    w->busy = 0;
    if (status != SC_OK)
        return raise_status(status, err);
    Py_RETURN_NONE;
}

/* the output arrays run() can fill, in sc_creature_output order */
enum run_key {
    KEY_ROOT_POSITION,
    KEY_ROOT_ROTATION,
    KEY_BONE_ROTATIONS,
    KEY_LEG_STATES,
    KEY_LEG_FLAGS,
    KEY_TARGETS,
    KEY_CONTACTS,
    KEY_CONTACT_NORMALS,
    KEY_COUNT
};

/* what one frame of an output key holds: width values per root, bone or leg */
enum run_per { PER_ROOT, PER_BONE, PER_LEG };

static const struct run_key_def {
    const char *name;
    elem_kind kind;
    enum run_per per;
    int width;
} run_keys[KEY_COUNT] = {
    {"root_position", ELEM_F64, PER_ROOT, 3},  {"root_rotation", ELEM_F64, PER_ROOT, 4},
    {"bone_rotations", ELEM_F64, PER_BONE, 4}, {"leg_states", ELEM_I32, PER_LEG, 1},
    {"leg_flags", ELEM_I32, PER_LEG, 1},       {"targets", ELEM_F64, PER_LEG, 3},
    {"contacts", ELEM_F64, PER_LEG, 3},        {"contact_normals", ELEM_F64, PER_LEG, 3},
};

/* one creature's output buffers for run() */
typedef struct run_output {
    int id;
    int held[KEY_COUNT]; /* views[k] was acquired */
    Py_buffer views[KEY_COUNT];
    Py_ssize_t row[KEY_COUNT]; /* elements per frame */
} run_output;

/* one creature's animated goal for run() */
typedef struct run_goal {
    int id;
    int held;
    Py_buffer view;
    sc_steering steering;
} run_goal;

/* the whole plan of one run() call; everything is acquired before the GIL is released */
typedef struct run_plan {
    sc_world *world;
    int frames;
    double dt;
    int output_count, goal_count;
    run_output *outputs;
    run_goal *goals;
    int goal_frames_applied; /* rows of the goals set so far */
    int prop_count;          /* props whose poses are written per frame (0: none asked) */
    int held_prop_position, held_prop_rotation, held_strikes;
    Py_buffer prop_position, prop_rotation; /* F*P*3 and F*P*4 */
    Py_buffer strikes;                      /* N*8: frame, creature, leg, x, y, z, speed, amount */
    Py_ssize_t strike_capacity;
    Py_ssize_t strike_count; /* rows written */
    int failed_id;           /* creature whose read failed, or -1 */
    char err[ERR_LEN];
} run_plan;

/* steps the world frame by frame and copies each frame into the plan's rows; no GIL needed */
static sc_status run_loop(run_plan *plan)
{
    sc_status status = SC_OK;
    for (int f = 0; f < plan->frames; f++) {
        /* animated goals for this frame */
        for (int g = 0; g < plan->goal_count; g++) {
            run_goal *goal = &plan->goals[g];
            const double *row = (const double *)goal->view.buf + (size_t)f * 3;
            goal->steering.goal.x = row[0];
            goal->steering.goal.y = row[1];
            goal->steering.goal.z = row[2];
            status = sc_world_set_steering(plan->world, goal->id, &goal->steering, plan->err,
                                           sizeof plan->err);
            if (status != SC_OK)
                return status;
        }
        plan->goal_frames_applied = f + 1;
        status = sc_world_step(plan->world, plan->dt, plan->err, sizeof plan->err);
        if (status != SC_OK)
            return status;

        /* point the C output struct at row f of every buffer and read */
        for (int o = 0; o < plan->output_count; o++) {
            run_output *out = &plan->outputs[o];
            sc_creature_output c = {0};
            double *rows[KEY_COUNT] = {0};
            for (int k = 0; k < KEY_COUNT; k++) {
                if (!out->held[k])
                    continue;
                if (run_keys[k].kind == ELEM_F64)
                    rows[k] = (double *)out->views[k].buf + (size_t)f * out->row[k];
            }
            c.bone_rotations = rows[KEY_BONE_ROTATIONS];
            c.targets = rows[KEY_TARGETS];
            c.contacts = rows[KEY_CONTACTS];
            c.contact_normals = rows[KEY_CONTACT_NORMALS];
            if (out->held[KEY_LEG_STATES])
                c.leg_states = (int32_t *)out->views[KEY_LEG_STATES].buf +
                               (size_t)f * out->row[KEY_LEG_STATES];
            if (out->held[KEY_LEG_FLAGS])
                c.leg_flags =
                    (int32_t *)out->views[KEY_LEG_FLAGS].buf + (size_t)f * out->row[KEY_LEG_FLAGS];
            status = sc_world_read_creature(plan->world, out->id, &c);
            if (status != SC_OK) {
                plan->failed_id = out->id;
                return status;
            }
            if (rows[KEY_ROOT_POSITION])
                memcpy(rows[KEY_ROOT_POSITION], c.root_position, sizeof c.root_position);
            if (rows[KEY_ROOT_ROTATION])
                memcpy(rows[KEY_ROOT_ROTATION], c.root_rotation, sizeof c.root_rotation);
        }
        /* the props' poses of this frame */
        for (int i = 0; i < plan->prop_count; i++) {
            double p[3], q[4];
            sc_world_read_prop(plan->world, i, p, q);
            if (plan->held_prop_position)
                memcpy((double *)plan->prop_position.buf + ((size_t)f * plan->prop_count + i) * 3,
                       p, sizeof p);
            if (plan->held_prop_rotation)
                memcpy((double *)plan->prop_rotation.buf + ((size_t)f * plan->prop_count + i) * 4,
                       q, sizeof q);
        }
        /* dusty strikes of this frame, while there is room */
        if (plan->held_strikes) {
            int n = sc_world_strike_count(plan->world);
            for (int k = 0; k < n && plan->strike_count < plan->strike_capacity; k++) {
                sc_strike strike;
                double *row = (double *)plan->strikes.buf + (size_t)plan->strike_count * 8;
                sc_world_read_strikes_at(plan->world, k, &strike);
                row[0] = f, row[1] = strike.creature, row[2] = strike.leg;
                row[3] = strike.position[0], row[4] = strike.position[1];
                row[5] = strike.position[2], row[6] = strike.speed, row[7] = strike.amount;
                plan->strike_count++;
            }
        }
    }
    return status;
}

/* releases every buffer a plan holds and its arrays */
static void run_plan_release(run_plan *plan)
{
    for (int o = 0; o < plan->output_count; o++) {
        for (int k = 0; k < KEY_COUNT; k++) {
            if (plan->outputs[o].held[k])
                PyBuffer_Release(&plan->outputs[o].views[k]);
        }
    }
    for (int g = 0; g < plan->goal_count; g++) {
        if (plan->goals[g].held)
            PyBuffer_Release(&plan->goals[g].view);
    }
    if (plan->held_prop_position)
        PyBuffer_Release(&plan->prop_position);
    if (plan->held_prop_rotation)
        PyBuffer_Release(&plan->prop_rotation);
    if (plan->held_strikes)
        PyBuffer_Release(&plan->strikes);
    PyMem_Free(plan->outputs);
    PyMem_Free(plan->goals);
}

/* acquires run()'s props dict ({"position": F*P*3, "rotation": F*P*4}) and strikes buffer */
static int run_plan_world_outputs(WorldObject *w, PyObject *props, PyObject *strikes,
                                  run_plan *plan)
{
    int count = sc_world_prop_count(w->world);
    char shape[64];
    if (props && props != Py_None) {
        PyObject *position, *rotation;
        if (!PyDict_Check(props)) {
            PyErr_SetString(PyExc_TypeError, "props: expected a dict of buffers or None");
            return -1;
        }
        position = PyDict_GetItemString(props, "position");
        rotation = PyDict_GetItemString(props, "rotation");
        if (PyDict_Size(props) != (position != NULL) + (rotation != NULL)) {
            PyErr_SetString(PyExc_ValueError, "props: the only keys are 'position' and 'rotation'");
            return -1;
        }
        plan->prop_count = count;
        if (position && position != Py_None) {
            snprintf(shape, sizeof shape, "F*P*3 with F = %d, P = %d", plan->frames, count);
            if (buffer_get_exact(position, "props['position']", ELEM_F64, 1,
                                 (Py_ssize_t)plan->frames * count * 3, shape,
                                 &plan->prop_position) < 0)
                return -1;
            plan->held_prop_position = 1;
        }
        if (rotation && rotation != Py_None) {
            snprintf(shape, sizeof shape, "F*P*4 with F = %d, P = %d", plan->frames, count);
            if (buffer_get_exact(rotation, "props['rotation']", ELEM_F64, 1,
                                 (Py_ssize_t)plan->frames * count * 4, shape,
                                 &plan->prop_rotation) < 0)
                return -1;
            plan->held_prop_rotation = 1;
        }
    }
    if (strikes && strikes != Py_None) {
        Py_ssize_t n;
        if (buffer_get(strikes, "strikes", ELEM_F64, 1, &plan->strikes, &n) < 0)
            return -1;
        plan->held_strikes = 1;
        if (n % 8 != 0) {
            PyErr_Format(PyExc_ValueError, "strikes: expected N*8 float64 values, got %zd", n);
            return -1;
        }
        plan->strike_capacity = n / 8;
    }
    return 0;
}

/* acquires the buffers of outputs[id] (a dict of any subset of run_keys) into out */
static int run_plan_output(WorldObject *w, int frames, int id, PyObject *dict, run_output *out)
{
    const sc_model *model = world_model(w, id);
    Py_ssize_t pos = 0;
    PyObject *key, *value;
    out->id = id;
    if (!PyDict_Check(dict)) {
        PyErr_Format(PyExc_TypeError, "outputs[%d]: expected a dict of buffers or None", id);
        return -1;
    }
    while (PyDict_Next(dict, &pos, &key, &value)) {
        const char *name = PyUnicode_Check(key) ? PyUnicode_AsUTF8AndSize(key, NULL) : NULL;
        char label[96], shape[96];
        int k;
        if (!name) {
            PyErr_Clear();
            PyErr_Format(PyExc_TypeError, "outputs[%d]: keys must be str", id);
            return -1;
        }
        for (k = 0; k < KEY_COUNT; k++) {
            if (strcmp(name, run_keys[k].name) == 0)
                break;
        }
        if (k == KEY_COUNT) {
            PyErr_Format(PyExc_ValueError, "outputs[%d]: unknown key '%s'", id, name);
            return -1;
        }
        if (value == Py_None)
            continue;
        switch (run_keys[k].per) {
        case PER_ROOT:
            out->row[k] = run_keys[k].width;
            snprintf(shape, sizeof shape, "F*%d with F = %d", run_keys[k].width, frames);
            break;
        case PER_BONE:
            out->row[k] = (Py_ssize_t)sc_model_bone_count(model) * run_keys[k].width;
            snprintf(shape, sizeof shape, "F*B*%d with F = %d, B = %d", run_keys[k].width, frames,
                     sc_model_bone_count(model));
            break;
        case PER_LEG:
            out->row[k] = (Py_ssize_t)sc_model_leg_count(model) * run_keys[k].width;
            if (run_keys[k].width == 1)
                snprintf(shape, sizeof shape, "F*L with F = %d, L = %d", frames,
                         sc_model_leg_count(model));
            else
                snprintf(shape, sizeof shape, "F*L*%d with F = %d, L = %d", run_keys[k].width,
                         frames, sc_model_leg_count(model));
            break;
        }
        snprintf(label, sizeof label, "outputs[%d]['%s']", id, run_keys[k].name);
        if (buffer_get_exact(value, label, run_keys[k].kind, 1, (Py_ssize_t)frames * out->row[k],
                             shape, &out->views[k]) < 0)
            return -1;
        out->held[k] = 1;
    }
    return 0;
}

/* fills plan from the outputs and goals sequences, acquiring every buffer */
static int run_plan_build(WorldObject *w, PyObject *outputs_obj, PyObject *goals_obj,
                          run_plan *plan)
{
    int count = (int)PyList_Size(w->models);
    PyObject *outputs = NULL, *goals = NULL;
    Py_ssize_t n;
    int rc = -1;

    outputs = PySequence_Tuple(outputs_obj);
    if (!outputs) {
        PyErr_SetString(PyExc_TypeError, "outputs: expected a list of dicts or None per creature");
        goto done;
    }
    n = PyTuple_Size(outputs);
    if (n > count) {
        PyErr_Format(PyExc_ValueError, "outputs: %zd entries but the world has %d creatures", n,
                     count);
        goto done;
    }
    plan->outputs = PyMem_Calloc(n > 0 ? (size_t)n : 1, sizeof *plan->outputs);
    if (!plan->outputs) {
        PyErr_NoMemory();
        goto done;
    }
    for (int i = 0; i < (int)n; i++) {
        PyObject *item = PyTuple_GetItem(outputs, i);
        if (item == Py_None)
            continue;
        /* count first, so a failure releases what this entry already acquired */
        plan->output_count++;
        if (run_plan_output(w, plan->frames, i, item, &plan->outputs[plan->output_count - 1]) < 0)
            goto done;
    }

    if (goals_obj && goals_obj != Py_None) {
        goals = PySequence_Tuple(goals_obj);
        if (!goals) {
            PyErr_SetString(PyExc_TypeError, "goals: expected a list of buffers or None");
            goto done;
        }
        n = PyTuple_Size(goals);
        if (n > count) {
            PyErr_Format(PyExc_ValueError, "goals: %zd entries but the world has %d creatures", n,
                         count);
            goto done;
        }
        plan->goals = PyMem_Calloc(n > 0 ? (size_t)n : 1, sizeof *plan->goals);
        if (!plan->goals) {
            PyErr_NoMemory();
            goto done;
        }
        for (int i = 0; i < (int)n; i++) {
            PyObject *item = PyTuple_GetItem(goals, i);
            run_goal *goal;
            char label[32], shape[48];
            if (item == Py_None)
                continue;
            if (w->steering[i].mode != SC_STEER_GOAL) {
                PyErr_Format(PyExc_ValueError,
                             "goals[%d]: creature %d's steering mode must be 'goal' "
                             "(call set_steering first)",
                             i, i);
                goto done;
            }
            goal = &plan->goals[plan->goal_count];
            goal->id = i;
            goal->steering = w->steering[i];
            snprintf(label, sizeof label, "goals[%d]", i);
            snprintf(shape, sizeof shape, "F*3 with F = %d", plan->frames);
            if (buffer_get_exact(item, label, ELEM_F64, 0, (Py_ssize_t)plan->frames * 3, shape,
                                 &goal->view) < 0)
                goto done;
            goal->held = 1;
            plan->goal_count++;
        }
    }
    rc = 0;
done:
    Py_XDECREF(outputs);
    Py_XDECREF(goals);
    return rc;
}

static PyObject *world_run(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"frames", "dt", "outputs", "goals", "props", "strikes", NULL};
    WorldObject *w = (WorldObject *)self;
    PyObject *outputs_obj, *goals_obj = Py_None, *props_obj = Py_None, *strikes_obj = Py_None;
    run_plan plan;
    sc_status status;
    memset(&plan, 0, sizeof plan);
    plan.failed_id = -1;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "idO|OOO:run", kwlist, &plan.frames, &plan.dt,
                                     &outputs_obj, &goals_obj, &props_obj, &strikes_obj))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    if (plan.frames < 0) {
        PyErr_Format(PyExc_ValueError, "frames: expected >= 0, got %d", plan.frames);
        return NULL;
    }
    plan.world = w->world;
    if (run_plan_build(w, outputs_obj, goals_obj, &plan) < 0 ||
        run_plan_world_outputs(w, props_obj, strikes_obj, &plan) < 0) {
        run_plan_release(&plan);
        return NULL;
    }

    /* the loop: no Python objects, no GIL */
    w->busy = 1;
    Py_BEGIN_ALLOW_THREADS;
    status = run_loop(&plan);
    Py_END_ALLOW_THREADS;
    w->busy = 0;

    /* the C world keeps the last goal it was given; remember it too */
    for (int g = 0; g < plan.goal_count && plan.goal_frames_applied > 0; g++) {
        const run_goal *goal = &plan.goals[g];
        const double *row =
            (const double *)goal->view.buf + (size_t)(plan.goal_frames_applied - 1) * 3;
        w->steering[goal->id].goal.x = row[0];
        w->steering[goal->id].goal.y = row[1];
        w->steering[goal->id].goal.z = row[2];
    }
    run_plan_release(&plan);
    if (status != SC_OK) {
        if (plan.failed_id >= 0)
            snprintf(plan.err, sizeof plan.err, "reading creature %d: %s", plan.failed_id,
                     sc_status_name(status));
        return raise_status(status, plan.err);
    }
    return PyLong_FromSsize_t(plan.strike_count);
}

static PyObject *world_read(PyObject *self, PyObject *args)
{
    WorldObject *w = (WorldObject *)self;
    const sc_model *model;
    sc_creature_output out = {0};
    int32_t leg_states[SC_MAX_LEGS], leg_flags[SC_MAX_LEGS];
    double targets[3 * SC_MAX_LEGS], contacts[3 * SC_MAX_LEGS], normals[3 * SC_MAX_LEGS];
    double *bone_rotations;
    PyObject *result = NULL;
    sc_status status;
    int id, bones, legs;
    if (!PyArg_ParseTuple(args, "i:read", &id))
        return NULL;
    if (world_check_idle(w) < 0 || world_check_id(w, id) < 0)
        return NULL;
    model = world_model(w, id);
    bones = sc_model_bone_count(model);
    legs = sc_model_leg_count(model);
    if (legs > SC_MAX_LEGS)
        legs = SC_MAX_LEGS;
    bone_rotations = PyMem_Malloc((size_t)(bones > 0 ? bones : 1) * 4 * sizeof(double));
    if (!bone_rotations)
        return PyErr_NoMemory();
    out.bone_rotations = bone_rotations;
    out.leg_states = leg_states;
    out.leg_flags = leg_flags;
    out.targets = targets;
    out.contacts = contacts;
    out.contact_normals = normals;
    status = sc_world_read_creature(w->world, id, &out);
    if (status != SC_OK) {
        PyMem_Free(bone_rotations);
        return raise_status(status, NULL);
    }
    result = Py_BuildValue(
        "{s:(ddd),s:(dddd),s:N,s:N,s:N,s:N,s:N,s:N}", "root_position", out.root_position[0],
        out.root_position[1], out.root_position[2], "root_rotation", out.root_rotation[0],
        out.root_rotation[1], out.root_rotation[2], out.root_rotation[3], "bone_rotations",
        rows_list(bone_rotations, bones, 4), "leg_states", ints_list(leg_states, legs), "leg_flags",
        ints_list(leg_flags, legs), "targets", rows_list(targets, legs, 3), "contacts",
        rows_list(contacts, legs, 3), "contact_normals", rows_list(normals, legs, 3));
    PyMem_Free(bone_rotations);
    return result;
}

static PyObject *world_body_state(PyObject *self, PyObject *args)
{
    WorldObject *w = (WorldObject *)self;
    sc_body_state state;
    sc_status status;
    int id;
    if (!PyArg_ParseTuple(args, "i:body_state", &id))
        return NULL;
    if (world_check_idle(w) < 0 || world_check_id(w, id) < 0)
        return NULL;
    status = sc_world_body_state(w->world, id, &state);
    if (status != SC_OK)
        return raise_status(status, NULL);
    return Py_BuildValue("{s:N,s:N,s:N,s:d,s:i}", "position", vec3_tuple(state.position),
                         "rotation", quat_tuple(state.rotation), "velocity",
                         vec3_tuple(state.velocity), "elevation", state.elevation, "anchored",
                         state.anchored);
}

static PyObject *world_nearest_surface(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"point", "max_distance", NULL};
    WorldObject *w = (WorldObject *)self;
    PyObject *point_obj;
    sc_vec3 point, hit, normal;
    double max_distance;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "Od:nearest_surface", kwlist, &point_obj,
                                     &max_distance))
        return NULL;
    if (world_check_idle(w) < 0 || arg_vec3(point_obj, "point", &point) < 0)
        return NULL;
    if (!sc_world_nearest_surface(w->world, point, max_distance, &hit, &normal))
        Py_RETURN_NONE;
    return Py_BuildValue("(NN)", vec3_tuple(hit), vec3_tuple(normal));
}

static PyObject *world_raycast(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"origin", "direction", "max_t", NULL};
    WorldObject *w = (WorldObject *)self;
    PyObject *origin_obj, *direction_obj;
    sc_vec3 origin, dir, normal;
    double max_t, t, length;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOd:raycast", kwlist, &origin_obj, &direction_obj,
                                     &max_t))
        return NULL;
    if (world_check_idle(w) < 0 || arg_vec3(origin_obj, "origin", &origin) < 0 ||
        arg_vec3(direction_obj, "direction", &dir) < 0)
        return NULL;
    /* the core wants a unit direction; t is then a distance in metres */
    length = sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z);
    if (!(length > 0.0) || !isfinite(length)) {
        PyErr_SetString(PyExc_ValueError, "direction: expected a finite non-zero vector");
        return NULL;
    }
    dir.x /= length;
    dir.y /= length;
    dir.z /= length;
    if (!sc_world_raycast(w->world, origin, dir, max_t, &t, &normal))
        Py_RETURN_NONE;
    return Py_BuildValue("(dN)", t, vec3_tuple(normal));
}

static const char *const shape_names[] = {"box", "sphere", "capsule", "cylinder", "convex", "mesh"};

static PyObject *world_add_prop(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"shape", "size",     "positions", "triangles", "dynamic",
                             "mass",  "position", "rotation",  "material",  NULL};
    WorldObject *w = (WorldObject *)self;
    const char *shape = "box";
    PyObject *size_obj = NULL, *positions_obj = Py_None, *triangles_obj = Py_None;
    PyObject *position_obj = NULL, *rotation_obj = NULL;
    Py_buffer positions, triangles;
    int held_positions = 0, held_triangles = 0, id = -1, k;
    char err[ERR_LEN] = "";
    sc_status status;
    sc_prop_def def = sc_default_prop_def();
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "|sOOOpdOOi:add_prop", kwlist, &shape, &size_obj,
                                     &positions_obj, &triangles_obj, &def.dynamic, &def.mass,
                                     &position_obj, &rotation_obj, &def.material))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    for (k = 0; k < (int)(sizeof shape_names / sizeof shape_names[0]); k++)
        if (strcmp(shape, shape_names[k]) == 0)
            break;
    if (k == (int)(sizeof shape_names / sizeof shape_names[0])) {
        PyErr_Format(PyExc_ValueError,
                     "shape: unknown '%s' (box, sphere, capsule, cylinder, convex or mesh)", shape);
        return NULL;
    }
    def.shape = (sc_prop_shape)k;
    if ((size_obj && arg_vec3(size_obj, "size", &def.size) < 0) ||
        (position_obj && arg_vec3(position_obj, "position", &def.position) < 0) ||
        (rotation_obj && arg_quat(rotation_obj, "rotation", &def.rotation) < 0))
        return NULL;
    if (positions_obj != Py_None) {
        Py_ssize_t n;
        if (buffer_get(positions_obj, "positions", ELEM_F64, 0, &positions, &n) < 0)
            goto done;
        held_positions = 1;
        if (n % 3 != 0 || n / 3 > INT32_MAX) {
            PyErr_Format(PyExc_ValueError, "positions: expected V*3 float64 values, got %zd", n);
            goto done;
        }
        def.positions = positions.buf;
        def.vertex_count = (int)(n / 3);
    }
    if (triangles_obj != Py_None) {
        Py_ssize_t n;
        if (buffer_get(triangles_obj, "triangles", ELEM_I32, 0, &triangles, &n) < 0)
            goto done;
        held_triangles = 1;
        if (n % 3 != 0 || n / 3 > INT32_MAX) {
            PyErr_Format(PyExc_ValueError, "triangles: expected T*3 int32 values, got %zd", n);
            goto done;
        }
        def.triangles = triangles.buf;
        def.triangle_count = (int)(n / 3);
    }
    status = sc_world_add_prop(w->world, &def, &id, err, sizeof err);
    if (status != SC_OK) {
        raise_status(status, err);
        id = -1;
    }
done:
    if (held_positions)
        PyBuffer_Release(&positions);
    if (held_triangles)
        PyBuffer_Release(&triangles);
    if (id < 0)
        return NULL;
    return PyLong_FromLong(id);
}

static PyObject *world_read_prop(PyObject *self, PyObject *args)
{
    WorldObject *w = (WorldObject *)self;
    int id;
    double p[3], q[4];
    if (!PyArg_ParseTuple(args, "i:read_prop", &id))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    if (sc_world_read_prop(w->world, id, p, q) != SC_OK) {
        PyErr_Format(PyExc_IndexError, "prop id %d out of range (the world has %d props)", id,
                     sc_world_prop_count(w->world));
        return NULL;
    }
    return Py_BuildValue("((ddd)(dddd))", p[0], p[1], p[2], q[0], q[1], q[2], q[3]);
}

static PyObject *world_set_prop_velocity(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"id", "linear", "angular", NULL};
    WorldObject *w = (WorldObject *)self;
    PyObject *linear_obj = NULL, *angular_obj = NULL;
    sc_vec3 linear = {0, 0, 0}, angular = {0, 0, 0};
    char err[ERR_LEN] = "";
    int id;
    sc_status status;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "i|OO:set_prop_velocity", kwlist, &id, &linear_obj,
                                     &angular_obj))
        return NULL;
    if (world_check_idle(w) < 0 || (linear_obj && arg_vec3(linear_obj, "linear", &linear) < 0) ||
        (angular_obj && arg_vec3(angular_obj, "angular", &angular) < 0))
        return NULL;
    status = sc_world_set_prop_velocity(w->world, id, linear, angular, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    Py_RETURN_NONE;
}

static PyObject *world_add_material(PyObject *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {"name",       "friction", "restitution", "adhesion",
                             "slip_angle", "dust",     NULL};
    WorldObject *w = (WorldObject *)self;
    sc_material_def def = sc_default_material_def();
    const char *name;
    Py_ssize_t name_len;
    char err[ERR_LEN] = "";
    int id = -1;
    sc_status status;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "s#|ddddd:add_material", kwlist, &name, &name_len,
                                     &def.friction, &def.restitution, &def.adhesion,
                                     &def.slip_angle_deg, &def.dust))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    if (name_len < 1 || name_len > SC_MATERIAL_NAME_MAX) {
        PyErr_Format(PyExc_ValueError, "name: expected 1..%d bytes, got %zd", SC_MATERIAL_NAME_MAX,
                     name_len);
        return NULL;
    }
    memcpy(def.name, name, (size_t)name_len);
    def.name[name_len] = 0;
    status = sc_world_add_material(w->world, &def, &id, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    return PyLong_FromLong(id);
}

static PyObject *world_find_material(PyObject *self, PyObject *args)
{
    WorldObject *w = (WorldObject *)self;
    const char *name;
    if (!PyArg_ParseTuple(args, "s:find_material", &name))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    return PyLong_FromLong(sc_world_find_material(w->world, name));
}

static PyObject *world_set_mesh_material(PyObject *self, PyObject *args)
{
    WorldObject *w = (WorldObject *)self;
    int mesh, material;
    char err[ERR_LEN] = "";
    sc_status status;
    if (!PyArg_ParseTuple(args, "ii:set_mesh_material", &mesh, &material))
        return NULL;
    if (world_check_idle(w) < 0)
        return NULL;
    status = sc_world_set_mesh_material(w->world, mesh, material, err, sizeof err);
    if (status != SC_OK)
        return raise_status(status, err);
    Py_RETURN_NONE;
}

static PyObject *world_read_strikes(PyObject *self, PyObject *unused)
{
    WorldObject *w = (WorldObject *)self;
    PyObject *list;
    (void)unused;
    if (world_check_idle(w) < 0)
        return NULL;
    int n = sc_world_strike_count(w->world);
    list = PyList_New(n);
    if (!list)
        return NULL;
    for (int k = 0; k < n; k++) {
        sc_strike s;
        sc_world_read_strikes_at(w->world, k, &s);
        PyObject *item = Py_BuildValue(
            "{s:i,s:i,s:i,s:(ddd),s:(ddd),s:d,s:d}", "creature", s.creature, "leg", s.leg,
            "material", s.material, "position", s.position[0], s.position[1], s.position[2],
            "normal", s.normal[0], s.normal[1], s.normal[2], "speed", s.speed, "amount", s.amount);
        if (!item) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SetItem(list, k, item);
    }
    return list;
}

static PyObject *world_get_prop_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(sc_world_prop_count(((WorldObject *)self)->world));
}

static PyObject *world_get_mesh_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(sc_world_mesh_count(((WorldObject *)self)->world));
}

static PyObject *world_get_material_count(PyObject *self, void *closure)
{
    (void)closure;
    return PyLong_FromLong(sc_world_material_count(((WorldObject *)self)->world));
}

static PyObject *world_repr(PyObject *self)
{
    return PyUnicode_FromFormat("<_scuttle.World with %zd creatures>",
                                PyList_Size(((WorldObject *)self)->models));
}

static PyObject *world_get_creature_count(PyObject *self, void *closure)
{
    WorldObject *w = (WorldObject *)self;
    (void)closure;
    if (world_check_idle(w) < 0)
        return NULL;
    return PyLong_FromLong(sc_world_creature_count(w->world));
}

static PyMethodDef world_methods[] = {
    {"add_mesh", (PyCFunction)(void (*)(void))world_add_mesh, METH_VARARGS | METH_KEYWORDS,
     "add_mesh(positions, triangles): adds a static triangle mesh from a V*3 float64 and a T*3 "
     "int32 buffer."},
    {"commit", world_commit, METH_NOARGS,
     "commit(): builds the acceleration structures; no mesh can be added afterwards."},
    {"add_creature", (PyCFunction)(void (*)(void))world_add_creature, METH_VARARGS | METH_KEYWORDS,
     "add_creature(model, position=(0, 0, 0), heading=0.0, scale=1.0, seed=1) -> int: adds a "
     "creature standing on the surface nearest position (heading in degrees) and returns its "
     "id."},
    {"set_steering", (PyCFunction)(void (*)(void))world_set_steering, METH_VARARGS | METH_KEYWORDS,
     "set_steering(id, mode='idle', velocity=(0, 0, 0), goal=(0, 0, 0), speed=0.0, "
     "arrive_radius=0.0): sets what creature id walks toward ('idle', 'velocity' or 'goal')."},
    {"step", world_step, METH_VARARGS,
     "step(dt): advances every creature by dt seconds with the GIL released."},
    {"run", (PyCFunction)(void (*)(void))world_run, METH_VARARGS | METH_KEYWORDS,
     "run(frames, dt, outputs, goals=None): steps frames times by dt without the GIL, writing "
     "row f of the buffers in outputs[i] after step f and taking creature i's goal from row f "
     "of goals[i]."},
    {"read", world_read, METH_VARARGS,
     "read(id) -> dict: returns creature id's current pose and leg states as tuples and lists."},
    {"body_state", world_body_state, METH_VARARGS,
     "body_state(id) -> dict(position, rotation, velocity, elevation, anchored): returns "
     "creature id's body state."},
    {"nearest_surface", (PyCFunction)(void (*)(void))world_nearest_surface,
     METH_VARARGS | METH_KEYWORDS,
     "nearest_surface(point, max_distance) -> (point, normal) or None: finds the closest "
     "surface point within max_distance."},
    {"raycast", (PyCFunction)(void (*)(void))world_raycast, METH_VARARGS | METH_KEYWORDS,
     "raycast(origin, direction, max_t) -> (t, normal) or None: casts a ray along the "
     "normalised direction and returns the first hit's distance and normal."},
    {"add_prop", (PyCFunction)(void (*)(void))world_add_prop, METH_VARARGS | METH_KEYWORDS,
     "add_prop(shape='box', size=(0.1, 0.1, 0.1), positions=None, triangles=None, "
     "dynamic=False, mass=1.0, position=(0, 0, 0), rotation=(1, 0, 0, 0), material=0) -> int: "
     "adds a prop before commit."},
    {"read_prop", world_read_prop, METH_VARARGS,
     "read_prop(id) -> (position, rotation): the prop frame in world."},
    {"set_prop_velocity", (PyCFunction)(void (*)(void))world_set_prop_velocity,
     METH_VARARGS | METH_KEYWORDS,
     "set_prop_velocity(id, linear=(0, 0, 0), angular=(0, 0, 0)): sets a dynamic prop moving."},
    {"add_material", (PyCFunction)(void (*)(void))world_add_material, METH_VARARGS | METH_KEYWORDS,
     "add_material(name, friction=0.8, restitution=0.0, adhesion=1000.0, slip_angle=180.0, "
     "dust=0.0) -> int: adds a material and returns its id."},
    {"find_material", world_find_material, METH_VARARGS,
     "find_material(name) -> int: the id of a material (case-insensitive), or -1."},
    {"set_mesh_material", world_set_mesh_material, METH_VARARGS,
     "set_mesh_material(mesh, material): gives the mesh-th static mesh a material."},
    {"read_strikes", world_read_strikes, METH_NOARGS,
     "read_strikes() -> list of dicts: the dusty foot strikes of the last step."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef world_getset[] = {
    {"creature_count", world_get_creature_count, NULL, "Number of creatures in the world.", NULL},
    {"prop_count", world_get_prop_count, NULL, "Number of props in the world.", NULL},
    {"mesh_count", world_get_mesh_count, NULL, "Number of static meshes in the world.", NULL},
    {"material_count", world_get_material_count, NULL,
     "Number of materials, the default one included.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyType_Slot world_slots[] = {
    {Py_tp_doc, "World(gravity=(0, 0, -9.81), substeps=4, max_creatures=256, max_props=1024): "
                "an environment, its props and the creatures walking on it."},
    {Py_tp_new, world_new},
    {Py_tp_dealloc, world_dealloc},
    {Py_tp_repr, world_repr},
    {Py_tp_methods, world_methods},
    {Py_tp_getset, world_getset},
    {0, NULL},
};

static PyType_Spec world_spec = {
    "_scuttle.World", sizeof(WorldObject), 0, Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
    world_slots,
};

/* ------------------------------------------------------------------------------------------ */
/* module                                                                                     */
/* ------------------------------------------------------------------------------------------ */

static struct PyModuleDef scuttle_module = {
    PyModuleDef_HEAD_INIT,
    "_scuttle",
    "Scuttle's C core: procedural arthropod locomotion (skeletons, attributes, models, worlds).",
    -1,
    NULL,
    NULL,
    NULL,
    NULL,
    NULL,
};

/* creates a heap type from spec and adds it to module; NULL on failure */
static PyTypeObject *add_type(PyObject *module, PyType_Spec *spec, const char *name)
{
    PyObject *type = PyType_FromSpec(spec);
    if (!type)
        return NULL;
    if (PyModule_AddObjectRef(module, name, type) < 0) {
        Py_DECREF(type);
        return NULL;
    }
    return (PyTypeObject *)type;
}

PyMODINIT_FUNC PyInit__scuttle(void)
{
    PyObject *module = PyModule_Create(&scuttle_module);
    if (!module)
        return NULL;
    scuttle_error = PyErr_NewExceptionWithDoc(
        "_scuttle.ScuttleError", "An error reported by the Scuttle core, with its message.", NULL,
        NULL);
    if (!scuttle_error || PyModule_AddObjectRef(module, "ScuttleError", scuttle_error) < 0)
        goto fail;
    skeleton_type = add_type(module, &skeleton_spec, "Skeleton");
    if (!skeleton_type)
        goto fail;
    attributes_type = add_type(module, &attributes_spec, "Attributes");
    if (!attributes_type)
        goto fail;
    model_type = add_type(module, &model_spec, "Model");
    if (!model_type)
        goto fail;
    world_type = add_type(module, &world_spec, "World");
    if (!world_type)
        goto fail;
    if (PyModule_AddIntConstant(module, "LEG_STANCE", SC_LEG_STANCE) < 0 ||
        PyModule_AddIntConstant(module, "LEG_SWING", SC_LEG_SWING) < 0 ||
        PyModule_AddIntConstant(module, "LEG_SEARCH", SC_LEG_SEARCH) < 0 ||
        PyModule_AddIntConstant(module, "FLAG_STRETCHED", SC_FLAG_STRETCHED) < 0 ||
        PyModule_AddIntConstant(module, "FLAG_HOP", SC_FLAG_HOP) < 0 ||
        PyModule_AddStringConstant(module, "__version__", sc_version()) < 0)
        goto fail;
    return module;
fail:
    Py_DECREF(module);
    return NULL;
}
