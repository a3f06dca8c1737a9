//! Arguments as Python hands them over, checked and converted here: every function takes
//! its arguments as Python objects and converts each with one of these helpers, so every
//! bad argument (a wrong type, a negative count, a NaN, an array of the wrong shape)
//! raises `ParameterError` naming the argument, with what was given and what is
//! accepted, instead of PyO3's and numpy's own conversion errors.

use std::fmt::Display;
use std::ops::RangeInclusive;

use numpy::{
    AllowTypeChange, PyArrayDescrMethods, PyArrayLike1, PyArrayLike2, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyOverflowError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyString};

use crate::errors;

/// An argument as Python passed it, before its check and conversion.
pub type Arg<'a, 'py> = &'a Bound<'py, PyAny>;

/// Longest rendering of a given value in a message: an array's repr can run to pages.
const SHOWN_CHARS: usize = 60;

/// The value as a message shows it: its repr, cut short when long.
pub fn shown(value: &Bound<'_, PyAny>) -> String {
    let repr = value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| format!("a {}", type_name(value)));
    if repr.chars().count() <= SHOWN_CHARS {
        repr
    } else {
        let head: String = repr.chars().take(SHOWN_CHARS - 3).collect();
        format!("{head}...")
    }
}

/// The value's type, and the value: `float 2.5`, `str '3'`.
fn typed(value: &Bound<'_, PyAny>) -> String {
    format!("{} {}", type_name(value), shown(value))
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}

/// The Rust integer types arguments convert to, with their range.
pub trait Integer: Copy + Display + TryFrom<i128> {
    const MIN: Self;
    const MAX: Self;
    fn wide(self) -> i128;
}

macro_rules! integer {
    ($($t:ty),*) => {$(
        impl Integer for $t {
            const MIN: Self = <$t>::MIN;
            const MAX: Self = <$t>::MAX;
            fn wide(self) -> i128 {
                self as i128
            }
        }
    )*};
}
integer!(u8, u32, u64, usize, i64);

/// `value` as an integer within `range` (a Python int or anything with `__index__`, such
/// as a numpy integer; not a bool, not a float), or the reason it is not one.
fn integer_reason<T: Integer>(
    value: &Bound<'_, PyAny>,
    range: &RangeInclusive<T>,
) -> Result<T, String> {
    let (lo, hi) = (*range.start(), *range.end());
    let open = (lo.wide() == T::MIN.wide(), hi.wide() == T::MAX.wide());
    let accepted = if open == (true, true) {
        "an integer".to_string()
    } else if open.1 {
        format!("an integer of at least {lo}")
    } else {
        format!("an integer from {lo} to {hi}")
    };
    if value.is_instance_of::<PyBool>() {
        return Err(format!("must be {accepted}, got {}", typed(value)));
    }
    let wide = match value.extract::<i128>() {
        Ok(v) => Some(v),
        Err(e) if e.is_instance_of::<PyOverflowError>(value.py()) => None,
        Err(_) => return Err(format!("must be {accepted}, got {}", typed(value))),
    };
    if let Some(v) = wide.filter(|v| (lo.wide()..=hi.wide()).contains(v)) {
        return Ok(T::try_from(v).ok().expect("within T's range"));
    }
    let below = match wide {
        Some(v) => v < lo.wide(),
        None => value.lt(0).unwrap_or(false),
    };
    let got = shown(value);
    Err(match open {
        (true, true) => format!("must be an integer from {lo} to {hi}, got {got}"),
        (_, true) if !below => format!("must be at most {hi}, got {got}"),
        _ => format!("must be {accepted}, got {got}"),
    })
}

/// Argument `field` as an integer within `range` (see [`integer_reason`]).
pub fn integer<T: Integer>(
    value: &Bound<'_, PyAny>,
    field: &str,
    range: RangeInclusive<T>,
) -> PyResult<T> {
    integer_reason(value, &range).map_err(|reason| errors::parameter(field, &reason))
}

/// Argument `field` as an integer of at least `min`.
pub fn at_least<T: Integer>(value: &Bound<'_, PyAny>, field: &str, min: T) -> PyResult<T> {
    integer(value, field, min..=T::MAX)
}

/// An optional argument of at least `min`: None stays None.
pub fn optional_at_least<T: Integer>(
    value: Option<&Bound<'_, PyAny>>,
    field: &str,
    min: T,
) -> PyResult<Option<T>> {
    value.map(|v| at_least(v, field, min)).transpose()
}

/// `value` as a finite float (a Python float or int, or anything with `__float__`; not a
/// bool), or the reason it is not one.
fn number_reason(value: &Bound<'_, PyAny>) -> Result<f64, String> {
    let refused = || format!("must be a finite number, got {}", typed(value));
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyString>() {
        return Err(refused());
    }
    // The command line's words for a NaN or an infinity (`--sea-level: must be finite,
    // got NaN`).
    match value.extract::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("must be finite, got {v}")),
        Err(_) => Err(refused()),
    }
}

/// Argument `field` as a finite float.
pub fn number(value: &Bound<'_, PyAny>, field: &str) -> PyResult<f64> {
    number_reason(value).map_err(|reason| errors::parameter(field, &reason))
}

/// An optional finite float: None stays None.
pub fn optional_number(value: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<Option<f64>> {
    value.map(|v| number(v, field)).transpose()
}

/// Argument `field` as a string (a name of a choice: the caller checks which).
pub fn text(value: &Bound<'_, PyAny>, field: &str) -> PyResult<String> {
    match value.cast::<PyString>() {
        Ok(s) => Ok(s.to_string()),
        Err(_) => Err(errors::parameter(
            field,
            &format!("must be a string, got {}", typed(value)),
        )),
    }
}

/// An optional string: None stays None.
pub fn optional_text(value: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<Option<String>> {
    value.map(|v| text(v, field)).transpose()
}

/// Argument `field` as a list of items, each converted by `item` (which gives the reason
/// an item is refused): a list, tuple, 1-D array or other iterable, not a string.
fn items<T>(
    value: &Bound<'_, PyAny>,
    field: &str,
    what: &str,
    item: impl Fn(&Bound<'_, PyAny>) -> Result<T, String>,
) -> PyResult<Vec<T>> {
    let not_a_list = || {
        errors::parameter(
            field,
            &format!("must be a list of {what}, got {}", typed(value)),
        )
    };
    if value.is_instance_of::<PyString>() || value.is_instance_of::<PyBytes>() {
        return Err(not_a_list());
    }
    let iter = value.try_iter().map_err(|_| not_a_list())?;
    iter.enumerate()
        .map(|(i, v)| {
            let v = v?;
            item(&v).map_err(|reason| errors::parameter(field, &format!("item {i} {reason}")))
        })
        .collect()
}

/// Argument `field` as a list of integers of at least `min`.
pub fn integers_at_least<T: Integer>(
    value: &Bound<'_, PyAny>,
    field: &str,
    min: T,
) -> PyResult<Vec<T>> {
    items(value, field, "integers", |v| {
        integer_reason(v, &(min..=T::MAX))
    })
}

/// Argument `field` as a list of finite floats.
pub fn numbers(value: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<f64>> {
    items(value, field, "numbers", number_reason)
}

/// `value` as a numpy array of `ndim` dimensions whose dtype is one of `kinds` (numpy's
/// kind letters), or a `ParameterError` saying what was given.
fn array<'py>(
    value: &Bound<'py, PyAny>,
    field: &str,
    ndim: usize,
    kinds: &[u8],
    holding: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let wanted = format!("must be a {ndim}-D array of {holding}");
    let refuse = |got: String| errors::parameter(field, &format!("{wanted}, got {got}"));
    let numpy = value.py().import("numpy")?;
    let converted = numpy
        .call_method1("asarray", (value,))
        .map_err(|_| refuse(typed(value)))?;
    let array = converted.cast::<PyUntypedArray>()?.clone();
    if array.ndim() != ndim {
        return Err(refuse(if array.ndim() == 0 {
            typed(value)
        } else {
            format!(
                "a {}-D array of shape {}",
                array.ndim(),
                shape(array.shape())
            )
        }));
    }
    let dtype = array.dtype();
    if !kinds.contains(&dtype.kind()) {
        return Err(refuse(format!("an array of dtype {}", dtype.str()?)));
    }
    Ok(array)
}

/// A shape as numpy writes it: `(10,)`, `(4, 4)`.
fn shape(dims: &[usize]) -> String {
    match dims {
        [n] => format!("({n},)"),
        _ => {
            let dims: Vec<String> = dims.iter().map(|d| d.to_string()).collect();
            format!("({})", dims.join(", "))
        }
    }
}

/// Argument `field` as a 1-D array of finite samples (any integer or float dtype, or a
/// list of numbers), copied into one buffer the worker thread can own.
pub fn samples(value: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<f64>> {
    let array = array(value, field, 1, b"iuf", "numbers")?;
    let typed: PyArrayLike1<'_, f64, AllowTypeChange> = array.extract()?;
    let values = typed.as_array().to_vec();
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(errors::parameter(
            field,
            &format!("must hold finite numbers, got {} at index {i}", values[i]),
        )),
        None => Ok(values),
    }
}

/// Argument `field` as an `(N, columns)` array of finite numbers (any integer or float
/// dtype, or nested lists), row by row.
pub fn rows<const C: usize>(value: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<[f64; C]>> {
    let array = array(value, field, 2, b"iuf", "numbers")?;
    let typed: PyArrayLike2<'_, f64, AllowTypeChange> = array.extract()?;
    let view = typed.as_array();
    if view.ncols() != C {
        let got = format!("an array of shape {}", shape(array.shape()));
        return Err(errors::parameter(
            field,
            &format!("must be an (N, {C}) array, got {got}"),
        ));
    }
    if let Some(i) = view.iter().position(|v| !v.is_finite()) {
        return Err(errors::parameter(
            field,
            &format!(
                "must hold finite numbers, got {} at [{}, {}]",
                view.iter().nth(i).expect("found above"),
                i / C,
                i % C
            ),
        ));
    }
    let rows = view.rows().into_iter();
    Ok(rows.map(|r| std::array::from_fn(|k| r[k])).collect())
}

/// Argument `field` as a 2-D mask, row-major, with its (rows, columns): booleans, or
/// numbers that are all 0 or 1 (a height map or an image given by mistake is refused,
/// not read as "nonzero is set").
pub fn mask(value: &Bound<'_, PyAny>, field: &str) -> PyResult<(Vec<bool>, (usize, usize))> {
    let array = array(value, field, 2, b"biuf", "booleans (or 0 and 1)")?;
    if array.dtype().kind() == b'b' {
        let cells: PyArrayLike2<'_, bool, AllowTypeChange> = array.extract()?;
        let view = cells.as_array();
        return Ok((view.iter().copied().collect(), view.dim()));
    }
    let numbers: PyArrayLike2<'_, f64, AllowTypeChange> = array.extract()?;
    let view = numbers.as_array();
    let (_, cols) = view.dim();
    match view.iter().position(|&v| v != 0.0 && v != 1.0) {
        Some(i) => Err(errors::parameter(
            field,
            &format!(
                "must hold only booleans or 0 and 1, got {} at [{}, {}]",
                view.iter().nth(i).expect("found above"),
                i / cols,
                i % cols
            ),
        )),
        None => Ok((view.iter().map(|&v| v == 1.0).collect(), view.dim())),
    }
}

/// Argument `field` as a bool: `True` or `False` (or a numpy bool), not a number or a
/// string that Python would call truthy.
pub fn flag(value: &Bound<'_, PyAny>, field: &str) -> PyResult<bool> {
    let numpy_bool = value
        .get_type()
        .name()
        .is_ok_and(|n| n.to_str().is_ok_and(|n| n == "bool"));
    if value.is_instance_of::<PyBool>() || numpy_bool {
        return value.is_truthy();
    }
    Err(errors::parameter(
        field,
        &format!("must be True or False, got {}", typed(value)),
    ))
}

/// Argument `field` as exactly `N` integers of at least `min` (a tuple or list), naming
/// what they are (`names`, as `(x, y, width, height)`) when refused.
pub fn integers_exactly<T: Integer, const N: usize>(
    value: &Bound<'_, PyAny>,
    field: &str,
    min: T,
    names: &str,
) -> PyResult<[T; N]> {
    let values = integers_at_least(value, field, min)?;
    let count = values.len();
    values.try_into().map_err(|_| {
        errors::parameter(
            field,
            &format!(
                "must be {N} integers {names}, got {count}: {}",
                shown(value)
            ),
        )
    })
}

/// An optional flag: None is False.
pub fn optional_flag(value: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<bool> {
    value.map_or(Ok(false), |v| flag(v, field))
}
