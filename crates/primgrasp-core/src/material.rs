//! Materials and the static friction coefficient of each material pair (paper section 5.1:
//! "the coefficient of friction for each contact [comes from] a lookup table of material
//! types").
//!
//! The default table holds GraspIt!'s defaults (docs/friction.md); the table is
//! symmetric, and `frictionless` gives 0 with anything. Users may add materials and pairs.

use std::collections::BTreeMap;

/// The material names of the default table.
pub const DEFAULT_MATERIALS: [&str; 7] = ["frictionless", "glass", "metal", "plastic", "wood", "rubber", "stone"];

/// A symmetric table of static friction coefficients between named materials.
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionTable {
    pairs: BTreeMap<(String, String), f64>,
}

/// A material pair missing from the table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("no friction coefficient for the material pair ({a}, {b}); known materials: {known}")]
pub struct UnknownMaterialPair {
    /// First material.
    pub a: String,
    /// Second material.
    pub b: String,
    /// The materials the table knows, comma separated.
    pub known: String,
}

fn key(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_owned(), b.to_owned())
    } else {
        (b.to_owned(), a.to_owned())
    }
}

impl Default for FrictionTable {
    /// GraspIt!'s default table.
    fn default() -> Self {
        let mut t = Self { pairs: BTreeMap::new() };
        for (a, b, mu) in [
            ("glass", "glass", 0.2),
            ("glass", "metal", 0.2),
            ("glass", "plastic", 0.2),
            ("glass", "wood", 0.3),
            ("glass", "rubber", 1.0),
            ("glass", "stone", 0.3),
            ("metal", "metal", 0.2),
            ("metal", "plastic", 0.2),
            ("metal", "wood", 0.3),
            ("metal", "rubber", 1.0),
            ("metal", "stone", 0.4),
            ("plastic", "plastic", 0.3),
            ("plastic", "wood", 0.4),
            ("plastic", "rubber", 1.0),
            ("plastic", "stone", 0.4),
            ("wood", "wood", 0.4),
            ("wood", "rubber", 1.0),
            ("wood", "stone", 0.6),
            ("rubber", "rubber", 2.0),
            ("rubber", "stone", 1.5),
            ("stone", "stone", 0.7),
        ] {
            t.set(a, b, mu);
        }
        for m in DEFAULT_MATERIALS {
            t.set("frictionless", m, 0.0);
        }
        t
    }
}

impl FrictionTable {
    /// An empty table.
    pub fn empty() -> Self {
        Self { pairs: BTreeMap::new() }
    }

    /// Set the coefficient of the pair (a, b), either order. `mu` must be finite and >= 0.
    pub fn set(&mut self, a: &str, b: &str, mu: f64) {
        assert!(mu.is_finite() && mu >= 0.0, "friction must be finite and >= 0, got {mu}");
        self.pairs.insert(key(a, b), mu);
    }

    /// The coefficient of the pair (a, b), either order.
    pub fn get(&self, a: &str, b: &str) -> Result<f64, UnknownMaterialPair> {
        self.pairs.get(&key(a, b)).copied().ok_or_else(|| UnknownMaterialPair {
            a: a.to_owned(),
            b: b.to_owned(),
            known: self.materials().join(", "),
        })
    }

    /// Every pair (a, b, mu) of the table, each once with `a <= b`, sorted.
    pub fn pairs(&self) -> impl Iterator<Item = (&str, &str, f64)> {
        self.pairs.iter().map(|((a, b), mu)| (a.as_str(), b.as_str(), *mu))
    }

    /// Every material named in the table, sorted.
    pub fn materials(&self) -> Vec<String> {
        let mut m: Vec<String> = self.pairs.keys().flat_map(|(a, b)| [a.clone(), b.clone()]).collect();
        m.sort();
        m.dedup();
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_symmetric_and_holds_the_graspit_values() {
        let t = FrictionTable::default();
        assert_eq!(t.get("plastic", "glass").unwrap(), 0.2);
        assert_eq!(t.get("glass", "plastic").unwrap(), 0.2);
        assert_eq!(t.get("wood", "glass").unwrap(), 0.3);
        assert_eq!(t.get("rubber", "rubber").unwrap(), 2.0);
        assert_eq!(t.get("frictionless", "rubber").unwrap(), 0.0);
        let err = t.get("plastic", "cheese").unwrap_err();
        assert!(err.to_string().contains("cheese") && err.to_string().contains("plastic"));
    }
}
