//! The map pictures of a refined sweep: drawn from the data the run returns
//! ([`sweep::refine::MapRun`]) or that its folder gives back
//! ([`sweep::refine::picture::RefinedFolder`]); the engine builds the data, this draws it.

use model::error::Error;
use model::map_data::MarkedMap;
use std::path::{Path, PathBuf};
use sweep::folder::SWEEP_FILE;
use sweep::refine::picture::RefinedFolder;

/// Draws `m` into the folder `out` (`<out>/<stem>.png`, `.svg`); returns the stem written.
pub fn draw(out: &Path, m: &MarkedMap) -> Result<PathBuf, Error> {
    let stem = out.join(&m.stem);
    plot::stability_map_marked(&stem, &m.title, &m.data, &m.marks)?;
    Ok(stem)
}

/// Draws the pictures of the refined folder `dir` into `out` (refusing existing ones unless
/// `overwrite`): `map_<p1>__<p2>` for one slice, `map_<p1>__<p2>__slice<k>` per slice k
/// otherwise (the slice's values in the title). Returns the stems written.
pub fn plot_folder(dir: &Path, out: &Path, overwrite: bool) -> Result<Vec<PathBuf>, Error> {
    let f = RefinedFolder::open(dir)?;
    let stems: Vec<PathBuf> = (0..f.slices()).map(|s| out.join(f.stem(s))).collect();
    if !overwrite {
        for st in &stems {
            for ext in ["png", "svg"] {
                let p = st.with_extension(ext);
                if std::fs::symlink_metadata(&p).is_ok() {
                    return Err(Error::Input(format!(
                        "{}: the picture exists; pass --overwrite to replace it, or choose another --out",
                        p.display()
                    )));
                }
            }
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    for s in 0..f.slices() {
        draw(out, &f.picture(s))?;
    }
    Ok(stems)
}

/// After `merge` into `dir`: a merged refined map of one slice gets its map picture, as the
/// unsharded run draws it; any other merged folder has none.
pub fn after_merge(dir: &Path) -> Result<(), Error> {
    if !sweep::refine::picture::is_refined(dir) {
        return Ok(());
    }
    let path = dir.join(SWEEP_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let plan = sweep::file::parse(&path, &text)?;
    match sweep::refine::parse(&plan, &path, &text)? {
        Some(sweep::refine::Table::Map(r)) if r.slices == 1 => {
            let f = RefinedFolder::open(dir)?;
            draw(dir, &f.picture(0)).map(|_| ())
        }
        _ => Ok(()),
    }
}
