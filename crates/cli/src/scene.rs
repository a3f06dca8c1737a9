//! `texfrac scene`: a built-in figure's scene as TOML, or the list of figures.

use texfrac_scene::{FIGURES, figure};

use crate::status::{Failure, bad_input, print_out};

/// `texfrac scene` arguments.
#[derive(clap::Args)]
pub(crate) struct SceneArgs {
    /// Figure name; omit to list them.
    name: Option<String>,
}

pub(crate) fn run(a: SceneArgs) -> Result<(), Failure> {
    let Some(n) = a.name.as_deref() else {
        let width = FIGURES.iter().map(|f| f.name.len()).max().unwrap_or(0);
        let list: String = FIGURES
            .iter()
            .map(|f| format!("{:<width$}  {}\n", f.name, f.caption))
            .collect();
        return print_out(&list);
    };
    match figure(n) {
        Some(f) => print_out(f.toml),
        None => {
            let names: Vec<&str> = FIGURES.iter().map(|f| f.name).collect();
            Err(bad_input(format!(
                "no figure named `{n}` (known: {})",
                names.join(", ")
            )))
        }
    }
}
