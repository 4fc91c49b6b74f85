//! The compact form of many obstacles of one kind in a scenario's `[[world.obstacles]]`: an
//! entry with `centers = [[x, y], …]` in place of `center` stands for one obstacle per centre,
//! every other key shared, named `name[k]` (k from 0, in the list's order) when the entry has
//! a name. Only circles and boxes take `centers`; a polygon lists its own vertices.
//!
//! ```toml
//! [[world.obstacles]]
//! shape = "circle"
//! name = "pillar"
//! radius = 0.15
//! centers = [[1.0, 2.0], [3.0, 1.0], [2.5, -1.0]]
//! ```
//!
//! reads exactly as three `[[world.obstacles]]` circles `pillar[0]`, `pillar[1]`, `pillar[2]`.
//! The list is expanded as it is read, so everything after (checks, the world, a scenario
//! written back) sees the single obstacles.
use serde::de::Error as _;
use serde::{Deserialize, Deserializer};

use crate::Obstacle;

/// The key of the compact form.
pub const CENTERS: &str = "centers";

/// `[[world.obstacles]]` with entries of the compact form expanded. An error names the entry
/// (`obstacles[i]`, with its name when it has one) and what is wrong with it.
pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Obstacle>, D::Error> {
    let entries = Vec::<toml::Table>::deserialize(d)?;
    let mut obstacles = Vec::with_capacity(entries.len());
    for (i, entry) in entries.into_iter().enumerate() {
        let label = match entry.get("name").and_then(toml::Value::as_str) {
            Some(name) => format!("obstacles[{i}] ({name})"),
            None => format!("obstacles[{i}]"),
        };
        expand(entry, &mut obstacles).map_err(|e| D::Error::custom(format!("{label}: {e}")))?;
    }
    Ok(obstacles)
}

/// One entry, single or compact, onto `out`.
fn expand(mut entry: toml::Table, out: &mut Vec<Obstacle>) -> Result<(), String> {
    let one = |table: toml::Table| {
        Obstacle::deserialize(toml::Value::Table(table)).map_err(|e| e.to_string())
    };
    let Some(centers) = entry.remove(CENTERS) else {
        out.push(one(entry)?);
        return Ok(());
    };
    let shape = entry.get("shape").and_then(toml::Value::as_str);
    if !matches!(shape, Some("circle" | "box")) {
        return Err(format!(
            "`{CENTERS}` is for shape = \"circle\" or \"box\" (found {}); a polygon lists its \
             vertices",
            shape.map_or("no shape".to_owned(), |s| format!("\"{s}\""))
        ));
    }
    if entry.contains_key("center") {
        return Err(format!(
            "give either `center` (one obstacle) or `{CENTERS}` (many), not both"
        ));
    }
    let centers: Vec<[f64; 2]> = centers
        .try_into()
        .map_err(|e| format!("`{CENTERS}` must be a list of [x, y] pairs in m: {e}"))?;
    if centers.is_empty() {
        return Err(format!("`{CENTERS}` is empty: give at least one [x, y]"));
    }
    let name = entry.remove("name");
    for (k, center) in centers.into_iter().enumerate() {
        let mut single = entry.clone();
        single.insert(
            "center".into(),
            toml::Value::try_from(center).map_err(|e| e.to_string())?,
        );
        if let Some(name) = name.as_ref().and_then(toml::Value::as_str) {
            single.insert("name".into(), format!("{name}[{k}]").into());
        } else if let Some(name) = &name {
            // Not a string: let the single form name the error.
            single.insert("name".into(), name.clone());
        }
        out.push(one(single).map_err(|e| format!("{CENTERS}[{k}]: {e}"))?);
    }
    Ok(())
}
