//! Conversions at the Python edge: array-likes to columns (with shape checks that name the
//! argument), columns to numpy arrays (copies), and Python values to and from `serde_json`
//! values, so keyword arguments go through the same serde structs as TOML configs.

use crate::error::invalid;
use dem_core::Error;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::de::DeserializeOwned;
use serde_json::{Map, Number, Value};

// ---------------------------------------------------------------------------------- arrays in

/// The `numpy` module (already imported by rust-numpy; this is a `sys.modules` lookup).
fn numpy_module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("numpy")
}

/// `numpy.asarray(obj, dtype=float64)` as a dynamic-dimension array, or a `ConfigError` naming
/// the argument.
pub fn as_f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    let np = numpy_module(py)?;
    let arr = np
        .call_method1("asarray", (obj, np.getattr("float64")?))
        .map_err(|e| {
            invalid(
                name,
                type_name(obj),
                format!("must be convertible to a float64 array ({})", e.value(py)),
            )
        })?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("shape ({n},)"),
        _ => format!(
            "shape ({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Points as `(n, 3)` (or one point as `(3,)`).
pub fn vec3s(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 3]>> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [3] => Ok(vec![[a[[0]], a[[1]], a[[2]]]]),
        [_, 3] => Ok(a.outer_iter().map(|r| [r[0], r[1], r[2]]).collect()),
        s => Err(invalid(
            name,
            shape_text(s),
            "must have shape (n, 3) (or (3,) for one)",
        )),
    }
}

/// One 3-vector.
pub fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [3] => Ok([a[[0]], a[[1]], a[[2]]]),
        s => Err(invalid(name, shape_text(s), "must have shape (3,)")),
    }
}

/// A 2-vector (x, y).
pub fn vec2(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 2]> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [2] => Ok([a[[0]], a[[1]]]),
        s => Err(invalid(name, shape_text(s), "must have shape (2,)")),
    }
}

/// A 3-vector for each of `n` items: `(3,)` is used for all, `(n, 3)` gives one each.
pub fn vec3_each(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<[f64; 3]>> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [3] => Ok(vec![[a[[0]], a[[1]], a[[2]]]; n]),
        [m, 3] if *m == n => Ok(a.outer_iter().map(|r| [r[0], r[1], r[2]]).collect()),
        s => Err(invalid(
            name,
            shape_text(s),
            format!("must have shape (3,) or ({n}, 3)"),
        )),
    }
}

/// A number for each of `n` items: a scalar is used for all, `(n,)` gives one each.
pub fn floats_each(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [] => Ok(vec![a[[]]; n]),
        [m] if *m == n => Ok(a.iter().copied().collect()),
        s => Err(invalid(
            name,
            if s.is_empty() {
                "scalar".into()
            } else {
                shape_text(s)
            },
            format!("must be a number or have shape ({n},)"),
        )),
    }
}

/// Ball ids: an int or a 1-D sequence of non-negative integers.
pub fn ids(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<u64>> {
    if obj.is_instance_of::<PyBool>() {
        return Err(invalid(
            name,
            obj.str()?.to_string(),
            "must be an integer id or a sequence of them",
        ));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<u64>().map(|v| vec![v]).map_err(|_| {
            invalid(
                name,
                obj.str().map(|s| s.to_string()).unwrap_or_default(),
                "ids are integers >= 1",
            )
        });
    }
    let py = obj.py();
    let np = numpy_module(py)?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        invalid(
            name,
            type_name(obj),
            format!(
                "must be an integer id or a sequence of them ({})",
                e.value(py)
            ),
        )
    })?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let size: usize = shape.iter().product();
    if shape.len() > 1 {
        return Err(invalid(
            name,
            shape_text(&shape),
            "must be an integer or 1-D",
        ));
    }
    if size == 0 {
        return Ok(Vec::new());
    }
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind != "i" && kind != "u" {
        return Err(invalid(
            name,
            format!("dtype {}", arr.getattr("dtype")?.str()?),
            "ids must be integers",
        ));
    }
    if kind == "i" {
        let min: i64 = arr.call_method0("min")?.extract()?;
        if min < 0 {
            return Err(invalid(name, min, "ids are integers >= 1"));
        }
    }
    let flat = arr
        .call_method1("astype", (np.getattr("uint64")?,))?
        .call_method0("ravel")?;
    let a = flat.cast_into::<PyArray1<u64>>()?;
    Ok(a.readonly().as_array().to_vec())
}

/// Pairs of ball ids as `(m, 2)`.
pub fn id_pairs(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<(u64, u64)>> {
    let py = obj.py();
    let np = numpy_module(py)?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        invalid(
            name,
            type_name(obj),
            format!("must be an (m, 2) array of ids ({})", e.value(py)),
        )
    })?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    match shape.as_slice() {
        [0] | [0, 2] => return Ok(Vec::new()),
        [_, 2] => {}
        s => return Err(invalid(name, shape_text(s), "must have shape (m, 2)")),
    }
    let flat = arr.call_method0("ravel")?;
    let v = ids(&flat, name)?;
    Ok(v.chunks_exact(2).map(|c| (c[0], c[1])).collect())
}

/// Triangles as an `(m, 3)` array of vertex indices (integers in 0..2³²).
pub fn index_triples(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[u32; 3]>> {
    let py = obj.py();
    let np = numpy_module(py)?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        invalid(
            name,
            type_name(obj),
            format!(
                "must be an (m, 3) array of vertex indices ({})",
                e.value(py)
            ),
        )
    })?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    match shape.as_slice() {
        [_, 3] => {}
        s => return Err(invalid(name, shape_text(s), "must have shape (m, 3)")),
    }
    if shape[0] == 0 {
        return Ok(Vec::new());
    }
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind != "i" && kind != "u" {
        return Err(invalid(
            name,
            format!("dtype {}", arr.getattr("dtype")?.str()?),
            "vertex indices must be integers",
        ));
    }
    let (lo, hi): (i128, i128) = (
        arr.call_method0("min")?.extract()?,
        arr.call_method0("max")?.extract()?,
    );
    if lo < 0 || hi > u32::MAX as i128 {
        return Err(invalid(
            name,
            if lo < 0 { lo } else { hi },
            "vertex indices are integers in [0, 4294967295]",
        ));
    }
    let flat = arr
        .call_method1("astype", (np.getattr("uint32")?,))?
        .call_method0("ravel")?;
    let a = flat.cast_into::<PyArray1<u32>>()?;
    let v = a.readonly().as_array().to_vec();
    Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// Three axis flags (x, y, z), from a bool (all three) or a sequence of three bools.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axes(pub [bool; 3]);

impl Axes {
    /// All three axes.
    pub const ALL: Axes = Axes([true; 3]);
}

impl<'a, 'py> FromPyObject<'a, 'py> for Axes {
    type Error = PyErr;
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let wrong = || {
            pyo3::exceptions::PyTypeError::new_err("must be a bool or a sequence of three bools")
        };
        if let Ok(b) = obj.cast::<PyBool>() {
            return Ok(Axes([b.is_true(); 3]));
        }
        let v: Vec<bool> = obj.extract().map_err(|_| wrong())?;
        match v.as_slice() {
            [a, b, c] => Ok(Axes([*a, *b, *c])),
            _ => Err(wrong()),
        }
    }
}

// ---------------------------------------------------------------------------------- arrays out

/// An `(n, N)` array of rows (a copy).
pub fn array_rows<'py, T: numpy::Element + Copy, const N: usize>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [T; N]>,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let n = rows.len();
    let mut flat = Vec::with_capacity(N * n);
    for r in rows {
        flat.extend_from_slice(&r);
    }
    let a = Array2::from_shape_vec((n, N), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// An `(n, 3)` float64 array (a copy).
pub fn array_n3<'py>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [f64; 3]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    array_rows(py, rows)
}

/// A 1-D array (a copy).
pub fn array1<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

/// A numpy array of strings (`dtype('<U…')`).
pub fn str_array<'py>(py: Python<'py>, v: Vec<String>) -> PyResult<Bound<'py, PyAny>> {
    let np = numpy_module(py)?;
    let list = PyList::new(py, v)?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", "str")?;
    np.call_method("array", (list,), Some(&kw))
}

// ---------------------------------------------------------------------------------- JSON

/// A Python value as JSON for serde. Non-finite floats are refused here (JSON cannot carry them
/// and no parameter accepts them), naming the key path.
pub fn to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(invalid(
            path,
            obj.str()?.to_string(),
            "integer out of range",
        ));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        let x = f.value();
        return Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| invalid(path, x, "must be finite"));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = Map::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| invalid(path, type_name(&k), "dict keys must be str"))?;
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            m.insert(k, to_json(&v, &sub)?);
        }
        return Ok(Value::Object(m));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (k, v) in obj.try_iter()?.enumerate() {
            out.push(to_json(&v?, &format!("{path}[{k}]"))?);
        }
        return Ok(Value::Array(out));
    }
    // numpy arrays and scalars (np.int64, np.bool_, ...): through their Python equivalents.
    if obj.hasattr("tolist")? && obj.hasattr("dtype")? {
        return to_json(&obj.call_method0("tolist")?, path);
    }
    if obj.hasattr("__index__")? {
        let i = obj.py().import("operator")?.call_method1("index", (obj,))?;
        return to_json(&i, path);
    }
    if obj.hasattr("__float__")? {
        let x: f64 = obj.extract()?;
        return Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| invalid(path, x, "must be finite"));
    }
    Err(invalid(
        path,
        type_name(obj),
        "must be a number, string, bool, None, list or dict",
    ))
}

/// Keyword arguments as a JSON object.
pub fn kwargs_map(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Map<String, Value>> {
    let mut m = Map::new();
    if let Some(d) = kwargs {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let val = to_json(&v, &k)?;
            m.insert(k, val);
        }
    }
    Ok(m)
}

/// A JSON value as a Python object.
pub fn from_json<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_bound_py_any(py)?
            } else if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)?
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?
            }
        }
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| from_json(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, from_json(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Deserializes `T` from a JSON object, as a [`Error::Config`] from `what` on failure. serde
/// names unknown and missing keys itself; for a value of the wrong type it does not, so the key
/// is found as the one whose removal changes the outcome (`skip`: keys never to blame, such as
/// the `model` tag the binding adds itself).
pub fn from_map<T: DeserializeOwned>(
    what: &str,
    map: &Map<String, Value>,
    skip: &[&str],
) -> Result<T, Error> {
    let first = match serde_json::from_value::<T>(Value::Object(map.clone())) {
        Ok(v) => return Ok(v),
        Err(e) => e.to_string(),
    };
    let names_key = first.starts_with("unknown field")
        || first.starts_with("missing field")
        || first.starts_with("unknown variant");
    let culprit = if names_key {
        None
    } else {
        map.keys()
            .filter(|k| !skip.contains(&k.as_str()))
            .find(|k| {
                let mut m = map.clone();
                m.remove(*k);
                match serde_json::from_value::<T>(Value::Object(m)) {
                    Ok(_) => true,
                    Err(e) => e.to_string() != first,
                }
            })
    };
    let message = match culprit {
        Some(k) => format!("`{k}` = {}: {first}", map[k]),
        None => first,
    };
    Err(Error::Config {
        source_name: what.to_string(),
        message,
    })
}

/// A serializable value as a Python object (through JSON).
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let j = serde_json::to_value(v)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    from_json(py, &j)
}

/// A mesh wall's spec from a file `path` or from optional `vertices` (n, 3) and `triangles`
/// (m, 3) arrays (the arguments of `Model.add_mesh_wall` and `clump_template_from_mesh`), with
/// its weld tolerance; `name` names it in errors.
pub fn mesh_spec(
    name: &str,
    path: Option<std::path::PathBuf>,
    vertices: Option<&Bound<'_, PyAny>>,
    triangles: Option<&Bound<'_, PyAny>>,
    weld_tolerance: Option<f64>,
) -> PyResult<dem_core::mesh::MeshWallSpec> {
    let mut spec = dem_core::mesh::MeshWallSpec::from_arrays(
        name,
        vertices
            .map(|v| vec3s(v, "vertices"))
            .transpose()?
            .unwrap_or_default(),
        triangles
            .map(|t| index_triples(t, "triangles"))
            .transpose()?
            .unwrap_or_default(),
    );
    spec.file = path;
    spec.weld_tolerance = weld_tolerance;
    Ok(spec)
}
