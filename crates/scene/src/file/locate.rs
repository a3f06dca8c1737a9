//! Locating fields in the text: field paths, the span-keeping syntax tree, and the
//! checks every table shares, each failing with the field's file position.

use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::LineIndex;
use crate::{SceneError, limits};

/// One step of a field path.
#[derive(Clone, Debug)]
pub(super) enum Seg {
    Key(String),
    Index(usize),
}

/// A dotted field path such as `object[2].radius`.
#[derive(Clone, Debug, Default)]
pub(super) struct FieldPath(pub(super) Vec<Seg>);

impl FieldPath {
    pub(super) fn key(&self, k: &str) -> FieldPath {
        let mut p = self.clone();
        p.0.push(Seg::Key(k.to_owned()));
        p
    }
    pub(super) fn index(&self, i: usize) -> FieldPath {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
    pub(super) fn render(&self) -> String {
        let mut s = String::new();
        for seg in &self.0 {
            match seg {
                Seg::Key(k) if s.is_empty() => s.push_str(k),
                Seg::Key(k) => {
                    let _ = write!(s, ".{k}");
                }
                Seg::Index(i) => {
                    let _ = write!(s, "[{i}]");
                }
            }
        }
        s
    }
}

/// Error context: the file's name, its text and line index, and (once an error needs it)
/// its span-keeping syntax tree.
pub(super) struct Ctx<'a> {
    pub(super) file: &'a str,
    text: &'a str,
    pub(super) lines: LineIndex<'a>,
    /// Parsed from `text` by the first error that looks up a field.
    tree: std::cell::OnceCell<Spanned<DeTable<'a>>>,
    /// Directory that relative image paths are resolved against.
    pub(super) base_dir: &'a Path,
    /// The files read so far besides the scene text (see [`crate::Scene::inputs`]).
    pub(super) inputs: std::cell::RefCell<Vec<PathBuf>>,
}

fn table_get<'t, 'i>(t: &'t DeTable<'i>, key: &str) -> Option<&'t Spanned<DeValue<'i>>> {
    t.iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .map(|(_, v)| v)
}

impl<'a> Ctx<'a> {
    /// The context of scene `text`, named `file`, whose relative paths resolve against
    /// `base_dir`.
    pub(super) fn new(file: &'a str, text: &'a str, base_dir: &'a Path) -> Ctx<'a> {
        Ctx {
            file,
            text,
            lines: LineIndex::new(text),
            tree: std::cell::OnceCell::new(),
            base_dir,
            inputs: Default::default(),
        }
    }

    fn root(&self) -> &Spanned<DeTable<'a>> {
        self.tree.get_or_init(|| {
            // Only a text that parsed once gets a context: it parses again.
            DeTable::parse(self.text).expect("the scene text parsed before")
        })
    }

    /// Span of the deepest existing prefix of `path`.
    pub(super) fn span_of(&self, path: &FieldPath) -> std::ops::Range<usize> {
        let root = self.root();
        let mut span = root.span();
        let mut cur: Option<&Spanned<DeValue<'_>>> = None;
        for seg in &path.0 {
            let next = match (seg, cur.map(|v| v.get_ref())) {
                (Seg::Key(k), None) => table_get(root.get_ref(), k),
                (Seg::Key(k), Some(DeValue::Table(t))) => table_get(t, k),
                (Seg::Index(i), Some(DeValue::Array(a))) => a.get(*i),
                _ => None,
            };
            match next {
                Some(v) => {
                    span = v.span();
                    cur = Some(v);
                }
                None => break,
            }
        }
        span
    }

    /// Field path of the deepest key (or array element) whose key or value text contains
    /// byte `offset`. Every branch is searched: a `[table]` header's span does not cover
    /// the keys under it.
    pub(super) fn path_at(&self, offset: usize) -> FieldPath {
        fn search_table(t: &DeTable<'_>, offset: usize, path: &mut FieldPath) -> bool {
            t.iter().any(|(k, child)| {
                path.0.push(Seg::Key(k.get_ref().to_string()));
                let found = search(child.get_ref(), offset, path)
                    || k.span().contains(&offset)
                    || child.span().contains(&offset);
                if !found {
                    path.0.pop();
                }
                found
            })
        }
        fn search(v: &DeValue<'_>, offset: usize, path: &mut FieldPath) -> bool {
            match v {
                DeValue::Table(t) => search_table(t, offset, path),
                DeValue::Array(a) => a.iter().enumerate().any(|(i, child)| {
                    path.0.push(Seg::Index(i));
                    let found =
                        search(child.get_ref(), offset, path) || child.span().contains(&offset);
                    if !found {
                        path.0.pop();
                    }
                    found
                }),
                _ => false,
            }
        }
        let mut path = FieldPath::default();
        search_table(self.root().get_ref(), offset, &mut path);
        path
    }

    /// Where the text of `path` starts.
    pub(super) fn origin(&self, path: &FieldPath) -> crate::scene::Origin {
        self.origin_at(self.span_of(path).start)
    }

    /// Where byte `offset` of the text is.
    pub(super) fn origin_at(&self, offset: usize) -> crate::scene::Origin {
        let (line, column) = self.lines.line_col(offset);
        crate::scene::Origin {
            file: self.file.to_owned(),
            line,
            column,
        }
    }

    pub(super) fn err(&self, path: &FieldPath, reason: impl Into<String>) -> SceneError {
        let span = self.span_of(path);
        SceneError {
            file: self.file.to_owned(),
            position: Some(self.lines.line_col(span.start)),
            field: path.render(),
            reason: reason.into(),
        }
    }

    pub(super) fn finite3(&self, path: &FieldPath, v: [f64; 3]) -> Result<DVec3, SceneError> {
        match finite3_problem(v) {
            Some(why) => Err(self.err(path, why)),
            None => Ok(DVec3::from_array(v)),
        }
    }

    pub(super) fn nonzero3(&self, path: &FieldPath, v: [f64; 3]) -> Result<DVec3, SceneError> {
        let d = self.finite3(path, v)?;
        if d.length_squared() == 0.0 || !d.length_squared().is_finite() {
            return Err(self.err(path, "must be a non-zero vector"));
        }
        Ok(d)
    }

    pub(super) fn color(&self, path: &FieldPath, v: [f64; 3]) -> Result<DVec3, SceneError> {
        match v.iter().position(|c| !(c.is_finite() && *c >= 0.0)) {
            Some(i) => Err(self.err(
                path,
                format!(
                    "component {i} must be finite and non-negative, got {}",
                    v[i]
                ),
            )),
            None => Ok(DVec3::from_array(v)),
        }
    }

    pub(super) fn positive(&self, path: &FieldPath, v: f64) -> Result<f64, SceneError> {
        match positive_problem(v) {
            Some(why) => Err(self.err(path, why)),
            None => Ok(v),
        }
    }

    /// Two positive finite extents, as `size` keys give them.
    pub(super) fn positive2(
        &self,
        path: &FieldPath,
        [w, d]: [f64; 2],
    ) -> Result<DVec2, SceneError> {
        Ok(DVec2::new(self.positive(path, w)?, self.positive(path, d)?))
    }

    pub(super) fn non_negative(&self, path: &FieldPath, v: f64) -> Result<f64, SceneError> {
        if !(v.is_finite() && v >= 0.0) {
            return Err(self.err(path, format!("must be non-negative and finite, got {v}")));
        }
        if v > limits::MAX_MAGNITUDE {
            return Err(self.err(path, too_large(v)));
        }
        Ok(v)
    }

    /// The value named `given` among `options`, or `default` when nothing is given; an
    /// unknown name fails, listing the names (`what` says what they name).
    pub(super) fn choice<T: Copy>(
        &self,
        path: &FieldPath,
        what: &str,
        given: Option<&str>,
        options: &[(&str, T)],
        default: T,
    ) -> Result<T, SceneError> {
        let Some(given) = given else {
            return Ok(default);
        };
        if let Some(&(_, value)) = options.iter().find(|(name, _)| *name == given) {
            return Ok(value);
        }
        let names: Vec<String> = options.iter().map(|(n, _)| format!("`{n}`")).collect();
        let list = match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => names.concat(),
        };
        Err(self.err(path, format!("unknown {what} `{given}`, expected {list}")))
    }

    /// Refuses more than `cap` items `what`, with `advice` on how to need fewer.
    pub(super) fn at_most(
        &self,
        path: &FieldPath,
        what: &str,
        (n, cap): (usize, usize),
        advice: &str,
    ) -> Result<(), SceneError> {
        if n > cap {
            return Err(self.err(
                path,
                format!(
                    "{n} {what} is over the cap of {cap} {}",
                    limits::within(advice)
                ),
            ));
        }
        Ok(())
    }

    pub(super) fn required<T: Copy>(
        &self,
        path: &FieldPath,
        v: Option<T>,
        what: &str,
    ) -> Result<T, SceneError> {
        v.ok_or_else(|| self.err(path, format!("missing field `{what}`")))
    }
}

/// Reads the bytes of image `name` (see [`file_bytes`]).
pub(super) fn image_bytes(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    name: &str,
) -> Result<(Vec<u8>, PathBuf), SceneError> {
    file_bytes(ctx, path, name, limits::MAX_IMAGE_BYTES, "image")
}

/// Reads the bytes of `name` (see [`file_reader`]).
pub(super) fn file_bytes(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    name: &str,
    cap: u64,
    what: &str,
) -> Result<(Vec<u8>, PathBuf), SceneError> {
    let (mut reader, full) = file_reader(ctx, path, name, cap, what)?;
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| ctx.err(path, format!("cannot read {what} {}: {e}", full.display())))?;
    Ok((bytes, full))
}

/// Opens `name`: a built-in asset (`builtin:NAME`) or a file relative to the scene's
/// directory, of at most `cap` bytes, for reading as a stream. Errors name the resolved
/// path and call it `what`.
pub(super) fn file_reader(
    ctx: &Ctx<'_>,
    path: &FieldPath,
    name: &str,
    cap: u64,
    what: &str,
) -> Result<(Box<dyn Read>, PathBuf), SceneError> {
    if let Some(asset) = name.strip_prefix("builtin:") {
        return match crate::assets::asset(asset) {
            Some(bytes) => Ok((Box::new(bytes), PathBuf::from(name))),
            None => Err(ctx.err(
                path,
                format!(
                    "no built-in {what} `{asset}` (built in: {})",
                    crate::assets::names().join(", ")
                ),
            )),
        };
    }
    let full = ctx.base_dir.join(name);
    let cannot =
        |e: std::io::Error| ctx.err(path, format!("cannot read {what} {}: {e}", full.display()));
    let file = std::fs::File::open(&full).map_err(cannot)?;
    let meta = file.metadata().map_err(cannot)?;
    if meta.len() > cap {
        return Err(ctx.err(
            path,
            format!(
                "{what} {} is {} bytes, over the cap of {cap} {}",
                full.display(),
                meta.len(),
                limits::within(&format!("use a smaller {what}"))
            ),
        ));
    }
    ctx.inputs.borrow_mut().push(full.clone());
    Ok((Box::new(file.take(cap)), full))
}

/// Why `v` is no finite point or vector of a magnitude the arithmetic renders, if it is
/// not (what [`Ctx::finite3`] checks, for values that are not keys of the file).
pub(super) fn finite3_problem(v: [f64; 3]) -> Option<String> {
    if let Some(i) = v.iter().position(|c| !c.is_finite()) {
        return Some(format!("component {i} must be finite, got {}", v[i]));
    }
    let i = v.iter().position(|c| c.abs() > limits::MAX_MAGNITUDE)?;
    Some(format!("component {i}: {}", too_large(v[i])))
}

/// Why `v` is no positive length the arithmetic renders, if it is not (what
/// [`Ctx::positive`] checks, for values that are not keys of the file).
pub(super) fn positive_problem(v: f64) -> Option<String> {
    if !(v.is_finite() && v > 0.0) {
        return Some(format!("must be positive and finite, got {v}"));
    }
    if v > limits::MAX_MAGNITUDE {
        return Some(too_large(v));
    }
    (v < limits::MIN_LENGTH).then(|| {
        format!(
            "{v:e} is too small to render: at least {:e}, where the intersection arithmetic's \
             products of squared lengths still hold in f64",
            limits::MIN_LENGTH
        )
    })
}

/// Why a magnitude past [`limits::MAX_MAGNITUDE`] is refused.
fn too_large(v: f64) -> String {
    format!(
        "{v:e} is too large to render: at most {:e} in magnitude, since the intersection \
         arithmetic squares lengths and multiplies squares, which would overflow f64",
        limits::MAX_MAGNITUDE
    )
}
