// The CPython extension module `_ramus`: grows a tree from grammar text and hands the mesh to
// Python as typed buffers (array.array 'f' / 'i' / 'I'), ready for Blender's foreach_set.
//
// Plain C API under the Limited API 3.10 (Py_LIMITED_API is set by CMake): one `.abi3.so` loads in
// CPython 3.10+ and in Blender 3.1+ (tested: 3.4, 4.2-5.3). Multi-phase initialisation, per-module
// state and heap types only (no static PyObjects), so the module can be loaded in several
// interpreters and reloaded.
// The C++ work runs with the GIL released; every C++ exception is caught on the worker side and
// turned into a Python exception after the GIL is taken back.
#include <Python.h>

#include "ramus/error.hpp"
#include "ramus/limits.hpp"
#include "ramus/lod.hpp"
#include "ramus/lsystem.hpp"
#include "ramus/pipeline.hpp"
#include "ramus/surfaces.hpp"
#include "ramus/turtle.hpp"
#include "ramus/view.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

// PyMemoryView_FromMemory is in the stable ABI since 3.3, its flag joined the Limited API headers
// only in 3.11; the value is fixed by the ABI.
#ifndef PyBUF_READ
#define PyBUF_READ 0x100
#endif

#ifndef RAMUS_VERSION
#define RAMUS_VERSION "0.0.0"
#endif

namespace {

// ---------------------------------------------------------------------------------------------
// Module state

struct ModuleState {
    PyObject* error;           // ramus.Error(Exception): base of the module's exceptions
    PyObject* grammar_error;   // ramus.GrammarError(Error, ValueError)
    PyObject* limit_error;     // ramus.LimitError(Error)
    PyObject* cancelled_error; // ramus.CancelledError(Error)
    PyObject* cancel_type;     // ramus.Cancel
    PyObject* array_type;      // array.array
    PyObject* json_loads;      // json.loads
};

ModuleState* state_of(PyObject* module) {
    return static_cast<ModuleState*>(PyModule_GetState(module));
}

// Casts a METH_VARARGS | METH_KEYWORDS function to the PyCFunction the method table stores.
template <typename F> PyCFunction as_cfunction(F* function) {
    return reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(function));
}

// A Python str from C++ bytes that may not be valid UTF-8 (grammar source lines).
PyObject* to_str(const std::string& s) {
    return PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "replace");
}

// Stores `value` (a new reference, may be null after a failed call) under `key`; steals it.
[[maybe_unused]] bool put(PyObject* dict, const char* key, PyObject* value) {
    if (value == nullptr) return false;
    const int rc = PyDict_SetItemString(dict, key, value);
    Py_DECREF(value);
    return rc == 0;
}

// ---------------------------------------------------------------------------------------------
// Cancel: a flag set from any thread (or Blender's modal Esc) and a progress counter the C++ work
// advances; both are atomics read and written without the GIL.

struct CancelObject {
    PyObject_HEAD std::atomic<bool> flag;
    std::atomic<std::uint64_t> progress;
};

CancelObject* as_cancel(PyObject* self) {
    return reinterpret_cast<CancelObject*>(self);
}

PyObject* cancel_new(PyTypeObject* type, PyObject* args, PyObject* kwargs) {
    static char* keywords[] = {nullptr};
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, ":Cancel", keywords)) return nullptr;
    auto alloc = reinterpret_cast<allocfunc>(PyType_GetSlot(type, Py_tp_alloc));
    if (alloc == nullptr) {
        PyErr_SetString(PyExc_SystemError, "Cancel: no tp_alloc");
        return nullptr;
    }
    PyObject* self = alloc(type, 0);
    if (self == nullptr) return nullptr;
    new (&as_cancel(self)->flag) std::atomic<bool>(false);
    new (&as_cancel(self)->progress) std::atomic<std::uint64_t>(0);
    return self;
}

void cancel_dealloc(PyObject* self) {
    PyTypeObject* type = Py_TYPE(self);
    // The atomics are trivially destructible; nothing to run before freeing.
    auto free_fn = reinterpret_cast<freefunc>(PyType_GetSlot(type, Py_tp_free));
    free_fn(self);
    Py_DECREF(type); // instances of heap types own a reference to their type
}

PyObject* cancel_set(PyObject* self, PyObject*) {
    as_cancel(self)->flag.store(true, std::memory_order_relaxed);
    Py_RETURN_NONE;
}

PyObject* cancel_clear(PyObject* self, PyObject*) {
    as_cancel(self)->flag.store(false, std::memory_order_relaxed);
    as_cancel(self)->progress.store(0, std::memory_order_relaxed);
    Py_RETURN_NONE;
}

PyObject* cancel_is_set(PyObject* self, PyObject*) {
    return PyBool_FromLong(as_cancel(self)->flag.load(std::memory_order_relaxed) ? 1 : 0);
}

PyObject* cancel_get_progress(PyObject* self, void*) {
    return PyLong_FromUnsignedLongLong(as_cancel(self)->progress.load(std::memory_order_relaxed));
}

PyObject* cancel_repr(PyObject* self) {
    const std::string text =
        std::string("<ramus.Cancel set=") +
        (as_cancel(self)->flag.load(std::memory_order_relaxed) ? "True" : "False") +
        " progress=" + std::to_string(as_cancel(self)->progress.load(std::memory_order_relaxed)) +
        ">";
    return to_str(text);
}

PyMethodDef cancel_methods[] = {
    {"set", cancel_set, METH_NOARGS, "Ask the running (or next) call to stop."},
    {"clear", cancel_clear, METH_NOARGS, "Reset the flag and the progress counter."},
    {"is_set", cancel_is_set, METH_NOARGS, "True once set() was called."},
    {nullptr, nullptr, 0, nullptr},
};

PyGetSetDef cancel_getset[] = {
    {"progress", cancel_get_progress, nullptr,
     "Units of work done by the call using this object (modules derived, nodes, rings...); "
     "readable from any thread while the call runs.",
     nullptr},
    {nullptr, nullptr, nullptr, nullptr, nullptr},
};

PyType_Slot cancel_slots[] = {
    {Py_tp_doc, const_cast<char*>("Cancel()\n--\n\nA cancel flag and progress counter for "
                                  "grow()/derive(). Pass it as cancel=; call set() from another "
                                  "thread to stop the work (CancelledError is raised).")},
    {Py_tp_new, reinterpret_cast<void*>(cancel_new)},
    {Py_tp_dealloc, reinterpret_cast<void*>(cancel_dealloc)},
    {Py_tp_repr, reinterpret_cast<void*>(cancel_repr)},
    {Py_tp_methods, cancel_methods},
    {Py_tp_getset, cancel_getset},
    {0, nullptr},
};

PyType_Spec cancel_spec = {
    "ramus.Cancel", static_cast<int>(sizeof(CancelObject)), 0, Py_TPFLAGS_DEFAULT, cancel_slots,
};

// ---------------------------------------------------------------------------------------------
// Failures: caught on the worker side (no Python calls without the GIL), raised afterwards.

struct Failure {
    enum class Kind { none, grammar, limit, cancelled, value, memory, runtime };
    Kind kind = Kind::none;
    std::string message;
    std::vector<ramus::Diagnostic> diagnostics;
    std::string limit;
    std::uint64_t value = 0;
    std::string how_to_raise;
    std::string option; // the keyword argument that raises the limit, e.g. "max_modules"
};

template <typename Work> void guarded(Failure& failure, Work&& work) noexcept {
    try {
        work();
    } catch (const ramus::GrammarError& e) {
        failure.kind = Failure::Kind::grammar;
        failure.message = e.what();
        failure.diagnostics = e.diagnostics();
    } catch (const ramus::LimitError& e) {
        failure.kind = Failure::Kind::limit;
        failure.message = e.what();
        failure.limit = e.limit();
        failure.value = e.value();
        failure.how_to_raise = e.how_to_raise();
        failure.option = e.option();
    } catch (const ramus::CancelledError& e) {
        failure.kind = Failure::Kind::cancelled;
        failure.message = e.what();
    } catch (const std::bad_alloc&) {
        failure.kind = Failure::Kind::memory;
        failure.message = "out of memory";
    } catch (const std::invalid_argument& e) {
        failure.kind = Failure::Kind::value;
        failure.message = e.what();
    } catch (const std::domain_error& e) {
        failure.kind = Failure::Kind::value;
        failure.message = e.what();
    } catch (const std::out_of_range& e) {
        failure.kind = Failure::Kind::value;
        failure.message = e.what();
    } catch (const std::exception& e) {
        failure.kind = Failure::Kind::runtime;
        failure.message = e.what();
    } catch (...) {
        failure.kind = Failure::Kind::runtime;
        failure.message = "unknown C++ exception";
    }
}

// Sets the attributes of a freshly made exception instance; false (with an exception set) on
// failure.
bool set_attr(PyObject* object, const char* name, PyObject* value) {
    if (value == nullptr) return false;
    const int rc = PyObject_SetAttrString(object, name, value);
    Py_DECREF(value);
    return rc == 0;
}

PyObject* diagnostic_tuple(const ramus::Diagnostic& d) {
    PyObject* file = to_str(d.file);
    PyObject* message = to_str(d.message);
    PyObject* result = nullptr;
    if (file != nullptr && message != nullptr)
        result = Py_BuildValue("(OiiO)", file, d.line, d.column, message);
    Py_XDECREF(file);
    Py_XDECREF(message);
    return result;
}

PyObject* diagnostics_list(const std::vector<ramus::Diagnostic>& diagnostics) {
    PyObject* list = PyList_New(0);
    if (list == nullptr) return nullptr;
    for (const auto& d : diagnostics) {
        PyObject* item = diagnostic_tuple(d);
        if (item == nullptr || PyList_Append(list, item) < 0) {
            Py_XDECREF(item);
            Py_DECREF(list);
            return nullptr;
        }
        Py_DECREF(item);
    }
    return list;
}

PyObject* warnings_list(const std::vector<ramus::Diagnostic>& warnings) {
    PyObject* list = PyList_New(0);
    if (list == nullptr) return nullptr;
    for (const auto& d : warnings) {
        PyObject* item = to_str(d.format(false));
        if (item == nullptr || PyList_Append(list, item) < 0) {
            Py_XDECREF(item);
            Py_DECREF(list);
            return nullptr;
        }
        Py_DECREF(item);
    }
    return list;
}

// Raises the Python exception for `failure`; always returns nullptr.
PyObject* raise(ModuleState* st, const Failure& failure) {
    PyObject* type = nullptr;
    switch (failure.kind) {
    case Failure::Kind::grammar:
        type = st->grammar_error;
        break;
    case Failure::Kind::limit:
        type = st->limit_error;
        break;
    case Failure::Kind::cancelled:
        type = st->cancelled_error;
        break;
    case Failure::Kind::memory:
        return PyErr_NoMemory();
    case Failure::Kind::value:
        type = PyExc_ValueError;
        break;
    case Failure::Kind::runtime:
    case Failure::Kind::none:
        type = st->error;
        break;
    }
    PyObject* message = to_str(failure.message);
    if (message == nullptr) return nullptr;
    PyObject* exc = PyObject_CallFunctionObjArgs(type, message, nullptr);
    if (exc == nullptr) {
        Py_DECREF(message);
        return nullptr;
    }
    bool ok = true;
    if (failure.kind == Failure::Kind::grammar) {
        // The first error gives the headline attributes; all of them are in .diagnostics.
        ramus::Diagnostic first;
        for (const auto& d : failure.diagnostics) {
            if (d.severity == ramus::Diagnostic::Severity::error) {
                first = d;
                break;
            }
        }
        if (first.message.empty() && !failure.diagnostics.empty()) first = failure.diagnostics[0];
        ok = set_attr(exc, "file", to_str(first.file)) &&
             set_attr(exc, "line", PyLong_FromLong(first.line)) &&
             set_attr(exc, "column", PyLong_FromLong(first.column)) &&
             set_attr(exc, "message",
                      to_str(first.message.empty() ? failure.message : first.message)) &&
             set_attr(exc, "diagnostics", diagnostics_list(failure.diagnostics));
    } else if (failure.kind == Failure::Kind::limit) {
        ok = set_attr(exc, "limit", to_str(failure.limit)) &&
             set_attr(exc, "value", PyLong_FromUnsignedLongLong(failure.value)) &&
             set_attr(exc, "how_to_raise", to_str(failure.how_to_raise)) &&
             set_attr(exc, "option", to_str(failure.option)) &&
             set_attr(exc, "message", Py_NewRef(message));
    }
    Py_DECREF(message);
    if (ok) PyErr_SetObject(type, exc);
    Py_DECREF(exc);
    return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Argument conversion

// None -> unset; a non-negative int (not a float or bool-like string) -> value.
bool to_u64(PyObject* object, const char* name, std::uint64_t max,
            std::optional<std::uint64_t>& out) {
    if (object == Py_None) return true;
    PyObject* index = PyNumber_Index(object);
    if (index == nullptr) {
        PyErr_Format(PyExc_TypeError, "%s must be an int or None", name);
        return false;
    }
    int overflow = 0;
    const long long signed_value = PyLong_AsLongLongAndOverflow(index, &overflow);
    if (signed_value == -1 && PyErr_Occurred()) {
        Py_DECREF(index);
        return false;
    }
    if (overflow < 0 || (overflow == 0 && signed_value < 0)) {
        Py_DECREF(index);
        PyErr_Format(PyExc_ValueError, "%s must be >= 0", name);
        return false;
    }
    unsigned long long value = static_cast<unsigned long long>(signed_value);
    if (overflow > 0) {
        value = PyLong_AsUnsignedLongLong(index);
        if (value == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
            Py_DECREF(index);
            return false;
        }
    }
    Py_DECREF(index);
    if (value > max) {
        PyErr_Format(PyExc_ValueError, "%s must be <= %llu", name,
                     static_cast<unsigned long long>(max));
        return false;
    }
    out = value;
    return true;
}

// Same, straight into a field that keeps its default when `object` is None.
template <typename T> bool to_field(PyObject* object, const char* name, T& field) {
    std::optional<std::uint64_t> value;
    if (!to_u64(object, name, static_cast<std::uint64_t>(std::numeric_limits<T>::max()), value))
        return false;
    if (value) field = static_cast<T>(*value);
    return true;
}

// None -> unset; a finite number > 0 -> value.
[[maybe_unused]] bool to_positive(PyObject* object, const char* name, std::optional<double>& out) {
    if (object == Py_None) return true;
    const double value = PyFloat_AsDouble(object);
    if (value == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        PyErr_Format(PyExc_TypeError, "%s must be a number or None", name);
        return false;
    }
    if (!std::isfinite(value) || value <= 0.0) {
        PyErr_Format(PyExc_ValueError, "%s must be a finite number > 0", name);
        return false;
    }
    out = value;
    return true;
}

// cancel= / progress=: None or a Cancel; a new reference in `held` (kept over the GIL-free part).
bool to_cancel(ModuleState* st, PyObject* object, const char* name, PyObject*& held) {
    if (object == Py_None) return true;
    if (!PyObject_TypeCheck(object, reinterpret_cast<PyTypeObject*>(st->cancel_type))) {
        PyErr_Format(PyExc_TypeError, "%s must be a ramus.Cancel or None", name);
        return false;
    }
    held = Py_NewRef(object);
    return true;
}

// The keyword arguments grow() and derive() share.
struct CommonArgs {
    std::string text;
    std::string filename = "<grammar>";
    std::string view; // `view=`: the cpfg view file's path (empty: none)
    ramus::DeriveOptions derive;
    PyObject* cancel = nullptr;       // owned
    PyObject* progress = nullptr;     // owned
    PyObject* console = nullptr;      // owned: `console=`, called with each printf line
    std::vector<std::string> printed; // the lines, collected while the GIL is released
    std::optional<std::uint64_t> max_nodes;

    CommonArgs() = default;
    CommonArgs(const CommonArgs&) = delete;
    CommonArgs& operator=(const CommonArgs&) = delete;
    ~CommonArgs() {
        Py_XDECREF(cancel);
        Py_XDECREF(progress);
        Py_XDECREF(console);
    }

    // Points the core's Control at the Cancel object(s); resets the progress counter.
    void connect() {
        CancelObject* p = progress != nullptr ? as_cancel(progress)
                          : cancel != nullptr ? as_cancel(cancel)
                                              : nullptr;
        if (cancel != nullptr) derive.control.cancel = &as_cancel(cancel)->flag;
        if (p != nullptr) {
            p->progress.store(0, std::memory_order_relaxed);
            derive.control.progress = &p->progress;
        }
        if (console != nullptr) {
            std::vector<std::string>* lines = &printed;
            derive.console = [lines](const std::string& line) { lines->push_back(line); };
        }
    }

    // Hands the collected printf lines to `console=` in order, on the calling thread (the GIL
    // held): after the core returns, so a slow or raising callback cannot stall or break it.
    // False with the callback's exception set.
    bool flush_console() {
        if (console == nullptr) return true;
        for (const std::string& line : printed) {
            PyObject* text =
                PyUnicode_DecodeUTF8(line.data(), static_cast<Py_ssize_t>(line.size()), "replace");
            PyObject* r =
                text != nullptr ? PyObject_CallFunctionObjArgs(console, text, nullptr) : nullptr;
            Py_XDECREF(text);
            if (r == nullptr) return false;
            Py_DECREF(r);
        }
        printed.clear();
        return true;
    }
};

struct RawCommon {
    PyObject* steps = Py_None;
    PyObject* seed = Py_None;
    PyObject* max_modules = Py_None;
    PyObject* max_parameters = Py_None;
    PyObject* max_steps = Py_None;
    PyObject* max_expression_depth = Py_None;
    PyObject* max_branch_depth = Py_None;
    PyObject* max_nodes = Py_None;
    PyObject* max_polygons = Py_None;
    PyObject* max_instances = Py_None;
    PyObject* max_block_instructions = Py_None;
    PyObject* max_printed_lines = Py_None;
    PyObject* cancel = Py_None;
    PyObject* progress = Py_None;
    PyObject* console = Py_None;
};

bool convert_common(ModuleState* st, const RawCommon& raw, CommonArgs& args) {
    std::optional<std::uint64_t> steps;
    ramus::Limits& limits = args.derive.limits;
    if (!to_u64(raw.steps, "steps", 0xFFFFFFFFull, steps) ||
        !to_u64(raw.seed, "seed", ~0ull, args.derive.seed) ||
        !to_field(raw.max_modules, "max_modules", limits.max_modules) ||
        !to_field(raw.max_parameters, "max_parameters", limits.max_parameters) ||
        !to_field(raw.max_steps, "max_steps", limits.max_steps) ||
        !to_field(raw.max_expression_depth, "max_expression_depth", limits.max_expression_depth) ||
        !to_field(raw.max_branch_depth, "max_branch_depth", limits.max_branch_depth) ||
        !to_u64(raw.max_nodes, "max_nodes", ~0ull, args.max_nodes) ||
        !to_field(raw.max_polygons, "max_polygons", limits.max_polygons) ||
        !to_field(raw.max_instances, "max_instances", limits.max_instances) ||
        !to_field(raw.max_block_instructions, "max_block_instructions",
                  limits.max_block_instructions) ||
        !to_field(raw.max_printed_lines, "max_printed_lines", limits.max_printed_lines) ||
        !to_cancel(st, raw.cancel, "cancel", args.cancel) ||
        !to_cancel(st, raw.progress, "progress", args.progress))
        return false;
    if (raw.console != Py_None) {
        if (PyCallable_Check(raw.console) == 0) {
            PyErr_SetString(PyExc_TypeError, "console must be a callable taking one str, or None");
            return false;
        }
        args.console = Py_NewRef(raw.console);
    }
    if (steps) args.derive.steps = static_cast<std::uint32_t>(*steps);
    args.connect();
    return true;
}

// After the core's work: its printf lines to `console=`, then its failure raised. False with an
// exception set when either failed (the core's failure wins over the callback's exception).
bool after_core(ModuleState* st, CommonArgs& common, const Failure& failure) {
    const bool printed = common.flush_console();
    if (failure.kind != Failure::Kind::none) {
        if (!printed) PyErr_Clear();
        raise(st, failure);
        return false;
    }
    return printed;
}

bool take_text(const char* text, Py_ssize_t length, const char* filename, CommonArgs& args,
               const char* view = nullptr) {
    try {
        args.text.assign(text, static_cast<std::size_t>(length));
        if (filename != nullptr) args.filename = filename;
        if (view != nullptr) args.view = view;
    } catch (const std::bad_alloc&) {
        PyErr_NoMemory();
        return false;
    }
    return true;
}

// ---------------------------------------------------------------------------------------------
// Typed buffers

// Converts any contiguous range of numbers (or of 3-vectors, flattened) to a vector of Out;
// moves when the type already matches.
template <typename Out, typename In> std::vector<Out> to_vector(In&& in) {
    using V = std::remove_cvref_t<decltype(*std::begin(in))>;
    if constexpr (std::is_same_v<std::remove_cvref_t<In>, std::vector<Out>> &&
                  std::is_rvalue_reference_v<In&&>) {
        return std::move(in);
    } else if constexpr (requires(const V& v) {
                             v.x;
                             v.y;
                             v.z;
                         }) {
        std::vector<Out> out;
        out.reserve(3 * std::size(in));
        for (const auto& v : in) {
            out.push_back(static_cast<Out>(v.x));
            out.push_back(static_cast<Out>(v.y));
            out.push_back(static_cast<Out>(v.z));
        }
        return out;
    } else {
        std::vector<Out> out;
        out.reserve(std::size(in));
        for (const auto& v : in)
            out.push_back(static_cast<Out>(v));
        return out;
    }
}

// array.array(typecode) filled with a copy of `values`.
template <typename T, typename Allocator>
PyObject* make_array(ModuleState* st, const char* typecode,
                     const std::vector<T, Allocator>& values) {
    PyObject* array = PyObject_CallFunction(st->array_type, "s", typecode);
    if (array == nullptr || values.empty()) return array;
    PyObject* view =
        PyMemoryView_FromMemory(const_cast<char*>(reinterpret_cast<const char*>(values.data())),
                                static_cast<Py_ssize_t>(values.size() * sizeof(T)), PyBUF_READ);
    if (view == nullptr) {
        Py_DECREF(array);
        return nullptr;
    }
    PyObject* done = PyObject_CallMethod(array, "frombytes", "O", view);
    Py_DECREF(view);
    if (done == nullptr) {
        Py_DECREF(array);
        return nullptr;
    }
    Py_DECREF(done);
    return array;
}

// ---------------------------------------------------------------------------------------------
// grow()

struct GrowResult {
    std::vector<ramus::Surface> view_surfaces; // the view file's `surface:` declarations
    std::vector<float> positions, radius, distance;
    std::vector<std::int32_t> triangles, branch_order;
    std::vector<std::int32_t> triangle_colours;  // per triangle: its segment's colour index
    std::vector<std::int32_t> triangle_textures; // per triangle: its @Tx id (empty: none set)
    std::vector<float> corner_uvs;               // u v per triangle corner (bark UVs)
    std::vector<float> seam_uvs, seam_blend;     // the seam map per corner, its weight per vertex
    // grow(edges=True) only, unsigned like Blender 3.4's MeshEdge.vertices, MeshLoop.edge_index
    // and MeshPolygon.loop_start: foreach_set copies a buffer in one pass only when its format
    // matches the property's signedness (about 5x faster than item by item).
    std::vector<std::uint32_t> edges, corner_edges, corner_starts;
    bool with_edges = false;
    // Instances: the surface as an index into surface_names (in order of first appearance).
    std::vector<std::string> surface_names;
    std::vector<std::int32_t> instance_surface;
    std::vector<float> instance_position, instance_heading, instance_left, instance_up,
        instance_scale, instance_rotation;
    std::vector<std::int32_t> instance_colour;
    std::vector<std::int32_t> instance_texture;
    // The leaf mesh (the polygons { }, triangulated; with realize_instances also the instances
    // drawn with the built-in surfaces): per vertex, per triangle.
    std::vector<float> leaf_positions, leaf_normals, leaf_uvs;
    std::vector<std::int32_t> leaf_triangles, leaf_colours, leaf_polygon, leaf_instance;
    std::size_t leaf_polygon_count = 0;
    std::size_t leaf_instance_count = 0;
    ramus::TreeWind wind; // per vertex of both meshes and per instance (docs/wind.md)
    std::string stats_json;
    std::vector<ramus::Diagnostic> warnings;
    std::uint32_t steps = 0;
    std::uint64_t seed = 0;
    std::uint64_t modules = 0;
    // grow(lod=K): the K levels of detail (ramus/lod.hpp), each with the arrays above and its
    // figures (lod_to_json) in stats_json.
    std::vector<GrowResult> lods;
};

void push3(std::vector<float>& out, const auto& v) {
    out.push_back(static_cast<float>(v.x));
    out.push_back(static_cast<float>(v.y));
    out.push_back(static_cast<float>(v.z));
}

// The mesh's edges, numbered in order of first use by the triangles' corners (deterministic), as
// vertex pairs (lower index first) and the edge of every corner (corner c of triangle t runs from
// vertex 3t+c to 3t+(c+1)%3). Blender takes both through foreach_set, which spares it
// update(calc_edges=True), its costliest step when a mesh is filled from Python. Edges sharing a
// lower vertex are chained per vertex; a vertex has a handful of them, so this is linear.
void compute_edges(std::size_t vertex_count, const std::vector<std::int32_t>& triangles,
                   std::vector<std::uint32_t>& edges, std::vector<std::uint32_t>& corner_edges) {
    std::vector<std::int32_t> head(vertex_count, -1), next;
    const std::size_t corners = triangles.size();
    next.reserve(corners / 2 + 16);
    edges.clear();
    edges.reserve(corners + 32);
    corner_edges.resize(corners);
    for (std::size_t c = 0; c < corners; ++c) {
        const std::size_t t = c - c % 3;
        const std::int32_t a = triangles[c], b = triangles[t + (c - t + 1) % 3];
        const std::int32_t lo = std::min(a, b), hi = std::max(a, b);
        std::int32_t e = head[static_cast<std::size_t>(lo)];
        while (e >= 0 &&
               edges[2 * static_cast<std::size_t>(e) + 1] != static_cast<std::uint32_t>(hi))
            e = next[static_cast<std::size_t>(e)];
        if (e < 0) {
            e = static_cast<std::int32_t>(next.size());
            next.push_back(head[static_cast<std::size_t>(lo)]);
            head[static_cast<std::size_t>(lo)] = e;
            edges.push_back(static_cast<std::uint32_t>(lo));
            edges.push_back(static_cast<std::uint32_t>(hi));
        }
        corner_edges[c] = static_cast<std::uint32_t>(e);
    }
}

// The grammar with its view file (`view=`, read first: its functions are func()'s).
ramus::Grammar parse_with_view(const CommonArgs& args, std::vector<ramus::Diagnostic>* warnings) {
    ramus::SourceOptions source;
    if (!args.view.empty())
        source.view = std::make_shared<const ramus::View>(ramus::read_view(args.view, warnings));
    return ramus::Grammar::parse(args.text, args.filename, warnings, args.derive.limits, source);
}

// One mesh's arrays (the tree's, or a level of detail's) into `result`.
void fill_meshes(GrowResult& result, ramus::Mesh&& mesh, ramus::LeafMesh&& leaves,
                 const std::vector<ramus::Instance>& instances, ramus::TreeWind&& wind) {
    result.positions = to_vector<float>(std::move(mesh.positions));
    result.triangles = to_vector<std::int32_t>(std::move(mesh.triangles));
    result.radius = to_vector<float>(std::move(mesh.radius));
    result.branch_order = to_vector<std::int32_t>(std::move(mesh.branch_order));
    result.distance = to_vector<float>(std::move(mesh.distance));
    result.triangle_colours = to_vector<std::int32_t>(std::move(mesh.colour));
    result.triangle_textures = to_vector<std::int32_t>(std::move(mesh.texture));
    result.corner_uvs = to_vector<float>(std::move(mesh.corner_uvs));
    result.seam_uvs = to_vector<float>(std::move(mesh.seam_uvs));
    result.seam_blend = to_vector<float>(std::move(mesh.seam_blend));
    if (result.with_edges) {
        compute_edges(result.positions.size() / 3, result.triangles, result.edges,
                      result.corner_edges);
        // Each triangle's first corner, for Blender's polygon loop_start (a Python range of a
        // million ints costs more than the whole edge numbering).
        result.corner_starts.resize(result.triangles.size() / 3);
        for (std::size_t t = 0; t < result.corner_starts.size(); ++t)
            result.corner_starts[t] = static_cast<std::uint32_t>(3 * t);
    }
    result.leaf_positions = std::move(leaves.positions);
    result.leaf_normals = std::move(leaves.normals);
    result.leaf_uvs = std::move(leaves.uvs);
    result.leaf_triangles = std::move(leaves.triangles);
    result.leaf_colours = std::move(leaves.colours);
    result.leaf_polygon = std::move(leaves.polygon);
    result.leaf_instance = std::move(leaves.instance);
    result.leaf_polygon_count = leaves.polygon_count;
    result.leaf_instance_count = leaves.instance_count;
    result.instance_surface.reserve(instances.size());
    for (const auto& in : instances) {
        auto name = std::find(result.surface_names.begin(), result.surface_names.end(), in.surface);
        if (name == result.surface_names.end())
            name = result.surface_names.insert(name, in.surface);
        result.instance_surface.push_back(
            static_cast<std::int32_t>(name - result.surface_names.begin()));
        push3(result.instance_position, in.position);
        push3(result.instance_heading, in.heading);
        push3(result.instance_left, in.left);
        push3(result.instance_up, in.up);
        push3(result.instance_scale, in.scale);
        push3(result.instance_rotation, ramus::euler_xyz(ramus::surface_rotation(in)));
        result.instance_colour.push_back(static_cast<std::int32_t>(in.colour));
        result.instance_texture.push_back(static_cast<std::int32_t>(in.texture));
    }
    result.wind = std::move(wind);
}

void grow_work(const CommonArgs& args, ramus::GrowOptions options,
               const ramus::LodOptions& lod_options, GrowResult& result) {
    const ramus::Grammar grammar = parse_with_view(args, &result.warnings);
    if (const ramus::View* view = grammar.view()) result.view_surfaces = view->surfaces;
    options.derive = args.derive;
    ramus::Tree tree = ramus::grow(grammar, options);

    result.steps = tree.derivation.steps;
    result.seed = tree.derivation.seed;
    result.modules = tree.derivation.word.size();
    for (auto& w : tree.warnings) {
        if (w.file.empty()) w.file = args.filename;
        result.warnings.push_back(std::move(w));
    }
    if (!lod_options.budget.empty()) {
        std::vector<ramus::LodLevel> levels = ramus::build_lods(tree, options, lod_options);
        for (std::size_t k = 0; k < levels.size(); ++k) {
            GrowResult& level = result.lods.emplace_back();
            level.with_edges = result.with_edges;
            level.steps = result.steps;
            level.seed = result.seed;
            level.modules = result.modules;
            level.stats_json = ramus::lod_to_json(levels[k], k);
            fill_meshes(level, std::move(levels[k].mesh), std::move(levels[k].leaves),
                        levels[k].instances, std::move(levels[k].wind));
        }
    }
    result.stats_json = ramus::stats_to_json(tree.stats);
    fill_meshes(result, std::move(tree.mesh), std::move(tree.leaves), tree.skeleton.instances,
                std::move(tree.wind));
}

// A tuple of str; nullptr with an exception set on failure.
PyObject* str_tuple(const std::vector<std::string>& items) {
    PyObject* tuple = PyTuple_New(static_cast<Py_ssize_t>(items.size()));
    if (tuple == nullptr) return nullptr;
    for (std::size_t i = 0; i < items.size(); ++i) {
        PyObject* item = to_str(items[i]);
        if (item == nullptr || PyTuple_SetItem(tuple, static_cast<Py_ssize_t>(i), item) < 0) {
            Py_DECREF(tuple);
            return nullptr;
        }
    }
    return tuple;
}

// {name: array ('i' or 'f'; a vector's x, y, z in a row)} of the wind data (docs/wind.md).
PyObject* wind_dict(ModuleState* st, const ramus::WindAttributes& wind) {
    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    for (const ramus::WindField& field : ramus::wind_fields(wind)) {
        PyObject* values =
            field.ints ? make_array(st, "i", *field.ints) : make_array(st, "f", *field.floats);
        if (!put(d, field.name, values)) {
            Py_DECREF(d);
            return nullptr;
        }
    }
    return d;
}

PyObject* instances_dict(ModuleState* st, const GrowResult& r) {
    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    if (!put(d, "count", PyLong_FromSize_t(r.instance_surface.size())) ||
        !put(d, "surface", make_array(st, "i", r.instance_surface)) ||
        !put(d, "surface_names", str_tuple(r.surface_names)) ||
        !put(d, "position", make_array(st, "f", r.instance_position)) ||
        !put(d, "heading", make_array(st, "f", r.instance_heading)) ||
        !put(d, "left", make_array(st, "f", r.instance_left)) ||
        !put(d, "up", make_array(st, "f", r.instance_up)) ||
        !put(d, "scale", make_array(st, "f", r.instance_scale)) ||
        !put(d, "rotation", make_array(st, "f", r.instance_rotation)) ||
        !put(d, "colour", make_array(st, "i", r.instance_colour)) ||
        !put(d, "texture", make_array(st, "i", r.instance_texture)) ||
        !put(d, "wind", wind_dict(st, r.wind.instances))) {
        Py_DECREF(d);
        return nullptr;
    }
    return d;
}

PyObject* surface_dict(ModuleState* st, const ramus::Surface& surface);

// {id: surface dict} of the view file's surfaces, like surfaces() for the built-in ones.
PyObject* view_surfaces_dict(ModuleState* st, const std::vector<ramus::Surface>& all) {
    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    for (const ramus::Surface& surface : all)
        if (!put(d, surface.id.c_str(), surface_dict(st, surface))) {
            Py_DECREF(d);
            return nullptr;
        }
    return d;
}

PyObject* result_dict(ModuleState* st, const GrowResult& r) {
    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    PyObject* stats_text = to_str(r.stats_json);
    PyObject* stats = stats_text != nullptr
                          ? PyObject_CallFunctionObjArgs(st->json_loads, stats_text, nullptr)
                          : nullptr;
    Py_XDECREF(stats_text);
    const bool ok = put(d, "positions", make_array(st, "f", r.positions)) &&
                    put(d, "triangles", make_array(st, "i", r.triangles)) &&
                    put(d, "corner_uvs", make_array(st, "f", r.corner_uvs)) &&
                    put(d, "seam_uvs", make_array(st, "f", r.seam_uvs)) &&
                    put(d, "seam_blend", make_array(st, "f", r.seam_blend)) &&
                    put(d, "radius", make_array(st, "f", r.radius)) &&
                    put(d, "branch_order", make_array(st, "i", r.branch_order)) &&
                    put(d, "distance", make_array(st, "f", r.distance)) &&
                    put(d, "vertex_count", PyLong_FromSize_t(r.positions.size() / 3)) &&
                    put(d, "triangle_count", PyLong_FromSize_t(r.triangles.size() / 3)) &&
                    put(d, "triangle_colours", make_array(st, "i", r.triangle_colours)) &&
                    put(d, "triangle_textures", make_array(st, "i", r.triangle_textures)) &&
                    put(d, "instances", instances_dict(st, r)) &&
                    put(d, "view_surfaces", view_surfaces_dict(st, r.view_surfaces)) &&
                    put(d, "wind", wind_dict(st, r.wind.branches)) &&
                    put(d, "leaf_wind", wind_dict(st, r.wind.leaves)) &&
                    put(d, "branch_count", PyLong_FromSize_t(r.wind.branch_count)) &&
                    put(d, "leaf_positions", make_array(st, "f", r.leaf_positions)) &&
                    put(d, "leaf_normals", make_array(st, "f", r.leaf_normals)) &&
                    put(d, "leaf_uvs", make_array(st, "f", r.leaf_uvs)) &&
                    put(d, "leaf_triangles", make_array(st, "i", r.leaf_triangles)) &&
                    put(d, "leaf_colours", make_array(st, "i", r.leaf_colours)) &&
                    put(d, "leaf_polygon", make_array(st, "i", r.leaf_polygon)) &&
                    put(d, "leaf_instance", make_array(st, "i", r.leaf_instance)) &&
                    put(d, "leaf_vertex_count", PyLong_FromSize_t(r.leaf_positions.size() / 3)) &&
                    put(d, "leaf_triangle_count", PyLong_FromSize_t(r.leaf_triangles.size() / 3)) &&
                    put(d, "leaf_polygon_count", PyLong_FromSize_t(r.leaf_polygon_count)) &&
                    put(d, "leaf_instance_count", PyLong_FromSize_t(r.leaf_instance_count)) &&
                    put(d, "stats", stats) && put(d, "warnings", warnings_list(r.warnings)) &&
                    put(d, "steps", PyLong_FromUnsignedLong(r.steps)) &&
                    put(d, "seed", PyLong_FromUnsignedLongLong(r.seed)) &&
                    put(d, "modules", PyLong_FromUnsignedLongLong(r.modules));
    if (ok && r.with_edges) {
        if (!put(d, "edges", make_array(st, "I", r.edges)) ||
            !put(d, "corner_edges", make_array(st, "I", r.corner_edges)) ||
            !put(d, "corner_starts", make_array(st, "I", r.corner_starts)) ||
            !put(d, "edge_count", PyLong_FromSize_t(r.edges.size() / 2))) {
            Py_DECREF(d);
            return nullptr;
        }
    }
    if (!ok) {
        Py_DECREF(d);
        return nullptr;
    }
    if (!r.lods.empty()) {
        PyObject* lods = PyList_New(static_cast<Py_ssize_t>(r.lods.size()));
        if (lods == nullptr || !put(d, "lods", lods)) {
            Py_DECREF(d);
            return nullptr;
        }
        for (std::size_t k = 0; k < r.lods.size(); ++k) {
            PyObject* level = result_dict(st, r.lods[k]);
            if (level == nullptr || PyList_SetItem(lods, static_cast<Py_ssize_t>(k), level) < 0) {
                Py_DECREF(d);
                return nullptr;
            }
        }
    }
    return d;
}

// grow(lod=K, lod_budget=[100, 50, ...]) -> the shares of LodOptions::budget (empty: no
// levels); false with ValueError / TypeError set on a bad count or entry.
bool lod_budget_from(int levels, PyObject* percentages, std::vector<double>& budget) {
    if (levels < 0 || levels > 32) {
        PyErr_SetString(PyExc_ValueError, "lod must be between 0 (no levels) and 32");
        return false;
    }
    if (percentages == Py_None) {
        if (levels > 0) budget = ramus::default_lod_budget(static_cast<std::size_t>(levels));
        return true;
    }
    const Py_ssize_t n = PySequence_Check(percentages) ? PySequence_Size(percentages) : -1;
    if (n < 0) {
        PyErr_Clear();
        PyErr_SetString(PyExc_TypeError, "lod_budget must be a sequence of percentages");
        return false;
    }
    for (Py_ssize_t i = 0; i < n; ++i) {
        PyObject* item = PySequence_GetItem(percentages, i);
        const double percent = item != nullptr ? PyFloat_AsDouble(item) : -1.0;
        Py_XDECREF(item);
        if (PyErr_Occurred()) return false;
        if (!(percent > 0.0 && percent <= 100.0)) {
            PyErr_Format(PyExc_ValueError, "lod_budget[%zd]: expected a percentage in (0, 100]", i);
            return false;
        }
        budget.push_back(percent / 100.0);
    }
    if (levels != 0 && static_cast<std::size_t>(levels) != budget.size()) {
        PyErr_Format(PyExc_ValueError, "lod=%d and lod_budget with %zu entries disagree", levels,
                     budget.size());
        return false;
    }
    return true;
}

PyObject* grow(PyObject* module, PyObject* args, PyObject* kwargs) {
    ModuleState* st = state_of(module);
    static const char* keywords[] = {"grammar",
                                     "steps",
                                     "seed",
                                     "resolution",
                                     "refine",
                                     "interval",
                                     "width_scale",
                                     "max_modules",
                                     "max_parameters",
                                     "max_steps",
                                     "max_expression_depth",
                                     "max_branch_depth",
                                     "max_nodes",
                                     "max_triangles",
                                     "max_polygons",
                                     "max_instances",
                                     "cancel",
                                     "progress",
                                     "filename",
                                     "edges",
                                     "threads",
                                     "realize_instances",
                                     "stats",
                                     "uvs",
                                     "bark_tile_width",
                                     "wind",
                                     "max_block_instructions",
                                     "max_printed_lines",
                                     "lod",
                                     "lod_budget",
                                     "view",
                                     "console",
                                     nullptr};
    const char* text = nullptr;
    Py_ssize_t length = 0;
    int lod = 0;
    PyObject* lod_budget = Py_None;
    int edges = 0;
    int diagnostics = 1;
    int realize_instances = 0;
    int uvs = 1;
    PyObject* bark_tile_width = Py_None;
    int wind = 1;
    int threads = 0;
    int resolution = 8;
    int refine = 1;
    PyObject* interval = Py_None;
    PyObject* width_scale = Py_None;
    PyObject* max_triangles = Py_None;
    const char* filename = "<grammar>";
    const char* view = nullptr;
    RawCommon raw;
    if (!PyArg_ParseTupleAndKeywords(
            args, kwargs, "s#|$OOipOOOOOOOOOOOOOspipppOpOOiOzO:grow", const_cast<char**>(keywords),
            &text, &length, &raw.steps, &raw.seed, &resolution, &refine, &interval, &width_scale,
            &raw.max_modules, &raw.max_parameters, &raw.max_steps, &raw.max_expression_depth,
            &raw.max_branch_depth, &raw.max_nodes, &max_triangles, &raw.max_polygons,
            &raw.max_instances, &raw.cancel, &raw.progress, &filename, &edges, &threads,
            &realize_instances, &diagnostics, &uvs, &bark_tile_width, &wind,
            &raw.max_block_instructions, &raw.max_printed_lines, &lod, &lod_budget, &view,
            &raw.console))
        return nullptr;

    CommonArgs common;
    if (!take_text(text, length, filename, common, view) || !convert_common(st, raw, common))
        return nullptr;
    if (resolution < 3 || resolution > 4096) {
        PyErr_SetString(PyExc_ValueError, "resolution must be between 3 and 4096");
        return nullptr;
    }
    if (threads < 0 || threads > 1024) {
        PyErr_SetString(PyExc_ValueError, "threads must be between 0 (one per core) and 1024");
        return nullptr;
    }
    ramus::GrowOptions options;
    std::optional<double> interval_value, tile_width_value;
    if (!to_positive(interval, "interval", interval_value) ||
        !to_positive(bark_tile_width, "bark_tile_width", tile_width_value) ||
        !to_positive(width_scale, "width_scale", options.width_scale) ||
        !to_field(max_triangles, "max_triangles", options.max_triangles))
        return nullptr;
    options.resolution = resolution;
    options.refine = refine != 0;
    options.threads = threads;
    options.realize_instances = realize_instances != 0;
    options.diagnostics = diagnostics != 0;
    options.wind = wind != 0;
    if (interval_value) options.interval = *interval_value;
    options.uvs = uvs != 0;
    if (tile_width_value) options.bark_tile_width = *tile_width_value;
    if (common.max_nodes) options.max_nodes = *common.max_nodes;

    ramus::LodOptions lod_options;
    lod_options.budget.clear();
    if (!lod_budget_from(lod, lod_budget, lod_options.budget)) return nullptr;

    GrowResult result;
    result.with_edges = edges != 0;
    Failure failure;
    PyThreadState* thread = PyEval_SaveThread();
    guarded(failure, [&] { grow_work(common, options, lod_options, result); });
    PyEval_RestoreThread(thread);
    if (!after_core(st, common, failure)) return nullptr;
    return result_dict(st, result);
}

// ---------------------------------------------------------------------------------------------
// skeleton(): the turtle's node tree (what the mesher meshes), for other mesher tools such as
// Blender's Skin modifier (scripts/bench_skin.py) and for inspection.

struct SkeletonResult {
    std::vector<float> positions, radius;
    std::vector<std::int32_t> parents, branch_order, colour;
    std::vector<ramus::Diagnostic> warnings;
    std::uint32_t steps = 0;
    std::uint64_t seed = 0;
    std::uint64_t modules = 0;
};

PyObject* skeleton(PyObject* module, PyObject* args, PyObject* kwargs) {
    ModuleState* st = state_of(module);
    static const char* keywords[] = {"grammar",
                                     "steps",
                                     "seed",
                                     "width_scale",
                                     "max_modules",
                                     "max_parameters",
                                     "max_steps",
                                     "max_expression_depth",
                                     "max_branch_depth",
                                     "max_nodes",
                                     "max_polygons",
                                     "max_instances",
                                     "cancel",
                                     "progress",
                                     "filename",
                                     "max_block_instructions",
                                     "max_printed_lines",
                                     "view",
                                     "console",
                                     nullptr};
    const char* text = nullptr;
    Py_ssize_t length = 0;
    PyObject* width_scale = Py_None;
    const char* filename = "<grammar>";
    const char* view = nullptr;
    RawCommon raw;
    if (!PyArg_ParseTupleAndKeywords(
            args, kwargs, "s#|$OOOOOOOOOOOOOsOOzO:skeleton", const_cast<char**>(keywords), &text,
            &length, &raw.steps, &raw.seed, &width_scale, &raw.max_modules, &raw.max_parameters,
            &raw.max_steps, &raw.max_expression_depth, &raw.max_branch_depth, &raw.max_nodes,
            &raw.max_polygons, &raw.max_instances, &raw.cancel, &raw.progress, &filename,
            &raw.max_block_instructions, &raw.max_printed_lines, &view, &raw.console))
        return nullptr;
    CommonArgs common;
    if (!take_text(text, length, filename, common, view) || !convert_common(st, raw, common))
        return nullptr;
    ramus::InterpretOptions interpret;
    if (!to_positive(width_scale, "width_scale", interpret.width_scale)) return nullptr;
    if (common.max_nodes) interpret.max_nodes = *common.max_nodes;
    interpret.limits = common.derive.limits;
    interpret.control = common.derive.control;

    SkeletonResult r;
    Failure failure;
    PyThreadState* thread = PyEval_SaveThread();
    guarded(failure, [&] {
        const ramus::Grammar grammar = parse_with_view(common, &r.warnings);
        const ramus::Derivation derivation = ramus::derive(grammar, common.derive);
        std::vector<ramus::Diagnostic> turtle_warnings;
        interpret.warnings = &turtle_warnings;
        const ramus::Skeleton tree =
            ramus::interpret(ramus::drawn_word(grammar, derivation.word, common.derive),
                             grammar.symbols(), grammar.turtle(), interpret);
        r.steps = derivation.steps;
        r.seed = derivation.seed;
        r.modules = derivation.word.size();
        r.positions = to_vector<float>(tree.position);
        r.radius = to_vector<float>(tree.radius);
        r.parents = tree.parent; // NodeId is int32; no_node is -1
        r.branch_order = to_vector<std::int32_t>(tree.branch_order);
        r.colour = to_vector<std::int32_t>(tree.colour);
        for (auto& w : turtle_warnings) {
            if (w.file.empty()) w.file = common.filename;
            r.warnings.push_back(std::move(w));
        }
    });
    PyEval_RestoreThread(thread);
    if (!after_core(st, common, failure)) return nullptr;

    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    const bool ok = put(d, "positions", make_array(st, "f", r.positions)) &&
                    put(d, "parents", make_array(st, "i", r.parents)) &&
                    put(d, "radius", make_array(st, "f", r.radius)) &&
                    put(d, "branch_order", make_array(st, "i", r.branch_order)) &&
                    put(d, "colour", make_array(st, "i", r.colour)) &&
                    put(d, "node_count", PyLong_FromSize_t(r.radius.size())) &&
                    put(d, "warnings", warnings_list(r.warnings)) &&
                    put(d, "steps", PyLong_FromUnsignedLong(r.steps)) &&
                    put(d, "seed", PyLong_FromUnsignedLongLong(r.seed)) &&
                    put(d, "modules", PyLong_FromUnsignedLongLong(r.modules));
    if (!ok) {
        Py_DECREF(d);
        return nullptr;
    }
    return d;
}

// ---------------------------------------------------------------------------------------------
// derive() and check()

PyObject* derive(PyObject* module, PyObject* args, PyObject* kwargs) {
    ModuleState* st = state_of(module);
    static const char* keywords[] = {"grammar",
                                     "steps",
                                     "seed",
                                     "drawn",
                                     "max_modules",
                                     "max_parameters",
                                     "max_steps",
                                     "max_expression_depth",
                                     "max_branch_depth",
                                     "cancel",
                                     "progress",
                                     "filename",
                                     "max_block_instructions",
                                     "max_printed_lines",
                                     "view",
                                     "console",
                                     nullptr};
    const char* text = nullptr;
    Py_ssize_t length = 0;
    int drawn = 0;
    const char* filename = "<grammar>";
    const char* view = nullptr;
    RawCommon raw;
    if (!PyArg_ParseTupleAndKeywords(
            args, kwargs, "s#|$OOpOOOOOOOsOOzO:derive", const_cast<char**>(keywords), &text,
            &length, &raw.steps, &raw.seed, &drawn, &raw.max_modules, &raw.max_parameters,
            &raw.max_steps, &raw.max_expression_depth, &raw.max_branch_depth, &raw.cancel,
            &raw.progress, &filename, &raw.max_block_instructions, &raw.max_printed_lines, &view,
            &raw.console))
        return nullptr;
    CommonArgs common;
    if (!take_text(text, length, filename, common, view) || !convert_common(st, raw, common))
        return nullptr;

    std::string word;
    Failure failure;
    PyThreadState* thread = PyEval_SaveThread();
    guarded(failure, [&] {
        const ramus::Grammar grammar = parse_with_view(common, nullptr);
        ramus::Derivation derivation = ramus::derive(grammar, common.derive);
        if (drawn != 0) {
            word = ramus::format_word(ramus::drawn_word(grammar, derivation.word, common.derive),
                                      grammar.symbols());
        } else {
            word = ramus::format_word(derivation.word, grammar.symbols());
        }
    });
    PyEval_RestoreThread(thread);
    if (!after_core(st, common, failure)) return nullptr;
    return to_str(word);
}

PyObject* check(PyObject* module, PyObject* args, PyObject* kwargs) {
    ModuleState* st = state_of(module);
    static const char* keywords[] = {"grammar", "filename", "view", nullptr};
    const char* text = nullptr;
    Py_ssize_t length = 0;
    const char* filename = "<grammar>";
    const char* view = nullptr;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "s#|$sz:check", const_cast<char**>(keywords),
                                     &text, &length, &filename, &view))
        return nullptr;
    CommonArgs common;
    if (!take_text(text, length, filename, common, view)) return nullptr;
    std::vector<ramus::Diagnostic> warnings;
    Failure failure;
    PyThreadState* thread = PyEval_SaveThread();
    guarded(failure, [&] { (void)parse_with_view(common, &warnings); });
    PyEval_RestoreThread(thread);
    if (failure.kind != Failure::Kind::none) return raise(st, failure);
    return warnings_list(warnings);
}

// ---------------------------------------------------------------------------------------------
// surfaces(): the built-in surfaces, for Blender to make its instance meshes from.

PyObject* surface_dict(ModuleState* st, const ramus::Surface& surface) {
    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    if (!put(d, "positions", make_array(st, "f", surface.positions)) ||
        !put(d, "normals", make_array(st, "f", surface.normals)) ||
        !put(d, "uvs", make_array(st, "f", surface.uvs)) ||
        !put(d, "triangles", make_array(st, "i", surface.triangles)) ||
        !put(d, "vertex_count", PyLong_FromSize_t(surface.vertex_count())) ||
        !put(d, "triangle_count", PyLong_FromSize_t(surface.triangle_count())) ||
        !put(d, "description", to_str(surface.description))) {
        Py_DECREF(d);
        return nullptr;
    }
    return d;
}

PyObject* surfaces(PyObject* module, PyObject*) {
    ModuleState* st = state_of(module);
    std::span<const ramus::Surface> all;
    try {
        all = ramus::builtin_surfaces();
    } catch (const std::bad_alloc&) {
        return PyErr_NoMemory();
    }
    PyObject* d = PyDict_New();
    if (d == nullptr) return nullptr;
    for (const ramus::Surface& surface : all) {
        if (!put(d, surface.id.c_str(), surface_dict(st, surface))) {
            Py_DECREF(d);
            return nullptr;
        }
    }
    return d;
}

PyObject* default_limits() {
    const ramus::Limits limits;
    const std::uint64_t max_nodes = ramus::GrowOptions{}.max_nodes;
    return Py_BuildValue(
        "{sKsKsIsIsIsKsKsKsKsK}", "max_modules",
        static_cast<unsigned long long>(limits.max_modules), "max_parameters",
        static_cast<unsigned long long>(limits.max_parameters), "max_steps",
        static_cast<unsigned int>(limits.max_steps), "max_expression_depth",
        static_cast<unsigned int>(limits.max_expression_depth), "max_branch_depth",
        static_cast<unsigned int>(limits.max_branch_depth), "max_nodes",
        static_cast<unsigned long long>(max_nodes), "max_polygons",
        static_cast<unsigned long long>(limits.max_polygons), "max_instances",
        static_cast<unsigned long long>(limits.max_instances), "max_block_instructions",
        static_cast<unsigned long long>(limits.max_block_instructions), "max_printed_lines",
        static_cast<unsigned long long>(limits.max_printed_lines));
}

// ---------------------------------------------------------------------------------------------
// The module

PyMethodDef module_methods[] = {
    {"grow", as_cfunction(grow), METH_VARARGS | METH_KEYWORDS,
     "grow(grammar, *, steps=None, seed=None, resolution=8, refine=True, interval=None,\n"
     "     width_scale=None, max_modules=None, max_parameters=None, max_steps=None,\n"
     "     max_expression_depth=None, max_branch_depth=None, max_nodes=None,\n"
     "     max_triangles=None, max_polygons=None, max_instances=None, cancel=None,\n"
     "     progress=None, filename='<grammar>', edges=False, threads=0,\n"
     "     realize_instances=False, stats=True, uvs=True, bark_tile_width=None,\n"
     "     wind=True, max_block_instructions=None, max_printed_lines=None, lod=0,\n"
     "     lod_budget=None, view=None, console=None)\n--\n\n"
     "Grows one tree from cpfg grammar text. Returns a dict: positions (array 'f', x y z per\n"
     "vertex), triangles (array 'i', 3 vertex indices each), radius/distance (array 'f') and\n"
     "branch_order (array 'i') per vertex, triangle_colours (array 'i', the colour index\n"
     "(`;` `,`) of each triangle's segment), triangle_textures (array 'i', its @Tx(id)\n"
     "texture id; empty when the grammar sets none), corner_uvs (array 'f', the bark UV u v of "
     "every\n"
     "triangle corner in triangle-corner order: 6 per triangle; empty with uvs=False; u round a\n"
     "branch in whole wraps, v along it, in tiles of bark_tile_width world units, default a\n"
     "quarter of the thickest branch's circumference; seams are edges whose two sides differ by\n"
     "whole numbers in u), seam_uvs (array 'f', laid out as corner_uvs: the seam blend's second\n"
     "map, the parent's bark carried over the base of each child that starts its own map) and\n"
     "seam_blend (array 'f' per vertex: that map's weight, 1 on the knot falling to 0 along the\n"
     "child's base), both empty with uvs=False, instances (dict of arrays, below), stats\n"
     "(dict), warnings (list of str), steps, seed, modules. None keeps the grammar's or the core's "
     "default.\n"
     "instances (~x, @O, @c, @o): count, surface (array 'i': index into surface_names, a tuple\n"
     "of ids such as 'l', 'sphere', 'disc' in order of first appearance), position, heading,\n"
     "left, up, scale (array 'f', x y z per instance; scale in length units along the surface's\n"
     "x y z), rotation (array 'f', XYZ Euler angles in radians of the rotation whose columns\n"
     "are (-left, heading, up): surface local -> world, as Blender's Instance on Points wants),\n"
     "colour, texture (array 'i': the @Tx id, 0 for none).\n"
     "The leaves come triangulated as a second mesh apart from the branches: the polygons { }\n"
     "and, with realize_instances=True, the instances whose surface is built in (surfaces())\n"
     "or declared by the view file (view_surfaces).\n"
     "leaf_positions, leaf_normals (array 'f', x y z per vertex, unit), leaf_uvs (array 'f',\n"
     "u v per vertex in [0, 1]), leaf_triangles (array 'i', 3 leaf vertex indices each,\n"
     "counter-clockwise about the normal), leaf_colours, leaf_polygon (the polygon's index, -1\n"
     "for an instance's triangle), leaf_instance (the instance's index, -1 for a polygon's)\n"
     "(array 'i' per leaf triangle), leaf_vertex_count, leaf_triangle_count,\n"
     "leaf_polygon_count, leaf_instance_count. max_polygons: most polygons made or open at\n"
     "once; max_instances: most instances; max_triangles bounds the branch and the leaf mesh\n"
     "each.\n"
     "Wind data (docs/wind.md): wind (per branch-mesh vertex), leaf_wind (per leaf vertex) and\n"
     "instances['wind'] (per instance), dicts of tree_* arrays ('i' for tree_branch,\n"
     "tree_level and tree_parent_branch, 'f' for the rest; a vector's x y z in a row);\n"
     "branch_count. wind=False leaves them empty (and the time they take).\n"
     "edges=True adds edges (array 'I', 2 vertex indices each, lower first), corner_edges\n"
     "(array 'I', the edge of corner c of triangle t, from vertex 3t+c to 3t+(c+1)%3),\n"
     "corner_starts (array 'I', 3t for triangle t: Blender's loop_start) and\n"
     "edge_count, so Blender can skip update(calc_edges=True). threads: threads building the\n"
     "knot patches (0: one per core); the mesh is the same for every count.\n"
     "stats=False skips the diagnostics (the collision report, triangle quality and fidelity:\n"
     "a quarter of a refined grow); stats['collisions'], ['min_angle_deg'],\n"
     "['share_under_10_deg'] and ['fidelity'] are then None. The mesh is the same either way.\n"
     "lod=K (or lod_budget, a sequence of percentages of LOD0's triangles, LOD0's 100 first;\n"
     "default 100, 50, 25, 10, then halving) adds lods: a list of K dicts, LOD0 first, each with\n"
     "the mesh, leaf, instance and wind arrays above and stats (the level's figures: triangles,\n"
     "budget, within_budget, resolution, prune_radius, simplified, ...; docs/user-guide.md).\n"
     "view: the path of a cpfg view file (FILE.v; docs/grammar.md \"View files\"), read with the\n"
     "files it names (relative to its folder): its settings win over the grammar's inline view\n"
     "commands, its functions are func(n, x)'s, its surfaces draw ~x; view_surfaces is then a\n"
     "dict id -> surface dict (as surfaces() gives) of its `surface:` declarations, which\n"
     "instances use before the built-in ones ({} without a view). Its errors are GrammarError\n"
     "naming the view file's (or the named file's) line and column.\n"
     "console: where the grammar's printf lines go: None, standard error (as `ramus` prints\n"
     "them); a callable, called with each line (str, no newline) in order, on the calling\n"
     "thread once the core has finished (also when it then raises: the lines printed before\n"
     "the error come first). At most max_printed_lines lines, then one that counts the rest.\n"
     "Raises GrammarError, LimitError, CancelledError, ValueError, MemoryError."},
    {"surfaces", surfaces, METH_NOARGS,
     "surfaces()\n--\n\n"
     "The built-in surfaces that instances are drawn with: a dict id -> dict of positions,\n"
     "normals (array 'f', x y z per vertex; unit), uvs (array 'f', u v per vertex in [0, 1]),\n"
     "triangles (array 'i', 3 vertex indices each, counter-clockwise about the normals),\n"
     "vertex_count, triangle_count and description. Ids: 'l' leaf (origin at the petiole, 1\n"
     "long along +y, 0.5 wide across x, normal +z), 'p' petal, 'n' needle, 'd' flower disc,\n"
     "'sphere' (unit radius, closed), 'disc' (unit radius, normal +z). Local x is the\n"
     "turtle's right (-left), y its heading, z its up: an instance's rotation maps them."},
    {"skeleton", as_cfunction(skeleton), METH_VARARGS | METH_KEYWORDS,
     "skeleton(grammar, *, steps=None, seed=None, width_scale=None, max_modules=None, ...,\n"
     "         max_nodes=None, max_polygons=None, max_instances=None, cancel=None,\n"
     "         progress=None,\n"
     "         filename='<grammar>', view=None, console=None)\n--\n\n"
     "The turtle's node tree, before meshing: a dict of positions (array 'f', x y z per node),\n"
     "parents (array 'i', -1 for a piece's root), radius (array 'f'), branch_order (array 'i'),\n"
     "colour (array 'i', the colour index `;` `,` of each node's segment), node_count, warnings, "
     "steps, seed, modules. A node's segment runs from its parent to it. console: as grow()'s."},
    {"derive", as_cfunction(derive), METH_VARARGS | METH_KEYWORDS,
     "derive(grammar, *, steps=None, seed=None, drawn=False, ..., filename='<grammar>',\n"
     "       view=None, console=None)\n--\n\n"
     "The derived word as `ramus derive` prints it (after the homomorphism when drawn).\n"
     "console: as grow()'s (the printf lines)."},
    {"check", as_cfunction(check), METH_VARARGS | METH_KEYWORDS,
     "check(grammar, *, filename='<grammar>', view=None)\n--\n\n"
     "Parses the grammar: raises GrammarError, or returns the list of warnings."},
    {nullptr, nullptr, 0, nullptr},
};

PyObject* new_exception(const char* name, const char* doc, PyObject* base1, PyObject* base2) {
    PyObject* bases = base2 != nullptr ? PyTuple_Pack(2, base1, base2) : PyTuple_Pack(1, base1);
    if (bases == nullptr) return nullptr;
    PyObject* type = PyErr_NewExceptionWithDoc(name, doc, bases, nullptr);
    Py_DECREF(bases);
    return type;
}

PyObject* import_attr(const char* module_name, const char* attr) {
    PyObject* module = PyImport_ImportModule(module_name);
    if (module == nullptr) return nullptr;
    PyObject* value = PyObject_GetAttrString(module, attr);
    Py_DECREF(module);
    return value;
}

// foreach_set needs buffers whose items are exactly float32 / int32.
bool check_itemsize(ModuleState* st, const char* typecode, long expected) {
    PyObject* array = PyObject_CallFunction(st->array_type, "s", typecode);
    if (array == nullptr) return false;
    PyObject* size = PyObject_GetAttrString(array, "itemsize");
    Py_DECREF(array);
    if (size == nullptr) return false;
    const long value = PyLong_AsLong(size);
    Py_DECREF(size);
    if (value == -1 && PyErr_Occurred()) return false;
    if (value != expected) {
        PyErr_Format(PyExc_ImportError, "ramus: array typecode '%s' has %ld-byte items, not %ld",
                     typecode, value, expected);
        return false;
    }
    return true;
}

int module_exec(PyObject* module) {
    ModuleState* st = state_of(module);
    st->error =
        new_exception("ramus.Error", "Base class of Ramus' errors.", PyExc_Exception, nullptr);
    if (st->error == nullptr || PyModule_AddObjectRef(module, "Error", st->error) < 0) return -1;
    st->grammar_error = new_exception(
        "ramus.GrammarError",
        "The grammar text is wrong. Attributes: file, line, column (1-based; 0 when unknown), "
        "message (the first error), diagnostics (list of (file, line, column, message)).",
        st->error, PyExc_ValueError);
    if (st->grammar_error == nullptr ||
        PyModule_AddObjectRef(module, "GrammarError", st->grammar_error) < 0)
        return -1;
    st->limit_error = new_exception(
        "ramus.LimitError",
        "A configured limit was reached. Attributes: limit (what was limited, in words), value, "
        "how_to_raise, option (the keyword argument that raises it, e.g. 'max_modules'), "
        "message.",
        st->error, nullptr);
    if (st->limit_error == nullptr ||
        PyModule_AddObjectRef(module, "LimitError", st->limit_error) < 0)
        return -1;
    st->cancelled_error =
        new_exception("ramus.CancelledError", "The call was cancelled through its Cancel object.",
                      st->error, nullptr);
    if (st->cancelled_error == nullptr ||
        PyModule_AddObjectRef(module, "CancelledError", st->cancelled_error) < 0)
        return -1;
    st->cancel_type = PyType_FromModuleAndSpec(module, &cancel_spec, nullptr);
    if (st->cancel_type == nullptr || PyModule_AddObjectRef(module, "Cancel", st->cancel_type) < 0)
        return -1;
    st->array_type = import_attr("array", "array");
    if (st->array_type == nullptr) return -1;
    st->json_loads = import_attr("json", "loads");
    if (st->json_loads == nullptr) return -1;
    if (!check_itemsize(st, "f", 4) || !check_itemsize(st, "i", 4) || !check_itemsize(st, "I", 4))
        return -1;
    if (PyModule_AddStringConstant(module, "__version__", RAMUS_VERSION) < 0) return -1;
    PyObject* limits = default_limits();
    if (limits == nullptr) return -1;
    const int rc = PyModule_AddObjectRef(module, "DEFAULT_LIMITS", limits);
    Py_DECREF(limits);
    return rc;
}

int module_traverse(PyObject* module, visitproc visit, void* arg) {
    ModuleState* st = state_of(module);
    if (st == nullptr) return 0;
    Py_VISIT(st->error);
    Py_VISIT(st->grammar_error);
    Py_VISIT(st->limit_error);
    Py_VISIT(st->cancelled_error);
    Py_VISIT(st->cancel_type);
    Py_VISIT(st->array_type);
    Py_VISIT(st->json_loads);
    return 0;
}

int module_clear(PyObject* module) {
    ModuleState* st = state_of(module);
    if (st == nullptr) return 0;
    Py_CLEAR(st->error);
    Py_CLEAR(st->grammar_error);
    Py_CLEAR(st->limit_error);
    Py_CLEAR(st->cancelled_error);
    Py_CLEAR(st->cancel_type);
    Py_CLEAR(st->array_type);
    Py_CLEAR(st->json_loads);
    return 0;
}

void module_free(void* module) {
    module_clear(static_cast<PyObject*>(module));
}

PyModuleDef_Slot module_slots[] = {
    {Py_mod_exec, reinterpret_cast<void*>(module_exec)},
    {0, nullptr},
};

PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT,
    "_ramus",
    "Ramus' native core: grow trees from L-system grammars into one closed triangle mesh.",
    static_cast<Py_ssize_t>(sizeof(ModuleState)),
    module_methods,
    module_slots,
    module_traverse,
    module_clear,
    module_free,
};

} // namespace

PyMODINIT_FUNC PyInit__ramus(void) {
    return PyModuleDef_Init(&module_def);
}
