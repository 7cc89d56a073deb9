//! The 55 fixed landmarks of the default rcssserver field (53 flags and 2 goals) that the agent
//! localises against, with their server-frame positions (rcssserver reference §2).

use crate::geometry::Vec2;
use std::collections::HashMap;

/// A landmark's short protocol name (`f c`, `f t r 10`, `g l`, ...) and its server position.
#[derive(Debug, Clone, PartialEq)]
pub struct Landmark {
    /// The name inside the object's parentheses, tokens joined by one space.
    pub name: String,
    /// Position in the server frame, metres.
    pub pos_server: Vec2,
}

/// Every landmark in the order rcssserver emits them in a see message.
pub fn all() -> Vec<Landmark> {
    let mut out = Vec::with_capacity(55);
    let mut add = |name: String, x: f64, y: f64| {
        out.push(Landmark {
            name,
            pos_server: Vec2::new(x, y),
        })
    };
    let fixed: [(&str, f64, f64); 19] = [
        ("f c", 0.0, 0.0),
        ("f c t", 0.0, -34.0),
        ("f c b", 0.0, 34.0),
        ("f r t", 52.5, -34.0),
        ("f r b", 52.5, 34.0),
        ("f l t", -52.5, -34.0),
        ("f l b", -52.5, 34.0),
        ("f g r b", 52.5, 7.01),
        ("g r", 52.5, 0.0),
        ("f g r t", 52.5, -7.01),
        ("f g l b", -52.5, 7.01),
        ("g l", -52.5, 0.0),
        ("f g l t", -52.5, -7.01),
        ("f p r b", 36.0, 20.16),
        ("f p r c", 36.0, 0.0),
        ("f p r t", 36.0, -20.16),
        ("f p l b", -36.0, 20.16),
        ("f p l c", -36.0, 0.0),
        ("f p l t", -36.0, -20.16),
    ];
    for (n, x, y) in fixed {
        add(n.to_string(), x, y);
    }
    for (edge, y) in [("t", -39.0), ("b", 39.0)] {
        add(format!("f {edge} 0"), 0.0, y);
        for (half, sign) in [("r", 1.0), ("l", -1.0)] {
            for k in [10, 20, 30, 40, 50] {
                add(format!("f {edge} {half} {k}"), sign * f64::from(k), y);
            }
        }
    }
    for (edge, x) in [("r", 57.5), ("l", -57.5)] {
        add(format!("f {edge} 0"), x, 0.0);
        for (half, sign) in [("t", -1.0), ("b", 1.0)] {
            for k in [10, 20, 30] {
                add(format!("f {edge} {half} {k}"), x, sign * f64::from(k));
            }
        }
    }
    out
}

/// A name-indexed landmark table.
#[derive(Debug, Clone)]
pub struct LandmarkTable {
    entries: Vec<Landmark>,
    by_name: HashMap<String, Vec2>,
}

impl Default for LandmarkTable {
    fn default() -> Self {
        let entries = all();
        let by_name = entries
            .iter()
            .map(|l| (l.name.clone(), l.pos_server))
            .collect();
        Self { entries, by_name }
    }
}

impl LandmarkTable {
    /// The server position of the landmark called `name`, if it is one.
    pub fn position(&self, name: &str) -> Option<Vec2> {
        self.by_name.get(name).copied()
    }

    /// Every landmark.
    pub fn entries(&self) -> &[Landmark] {
        &self.entries
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn there_are_55_landmarks_with_distinct_names() {
        let all = super::all();
        assert_eq!(all.len(), 55);
        let mut names: Vec<_> = all.iter().map(|l| l.name.clone()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 55);
        let t = super::LandmarkTable::default();
        assert_eq!(
            t.position("f b r 30").map(|p| (p.x, p.y)),
            Some((30.0, 39.0))
        );
        assert_eq!(
            t.position("f l t 20").map(|p| (p.x, p.y)),
            Some((-57.5, -20.0))
        );
    }
}
