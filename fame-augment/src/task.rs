//! The two segmentation tasks of the paper's experiment (chairs and tables): which library
//! category they take, which part classes the network learns, and which semantic names
//! fall in each class.

use std::collections::BTreeSet;
use std::fmt;
use std::str::FromStr;

use fame_geom::{Label, Semantic};

/// A segmentation task: one category of the shape library, segmented into a few part
/// classes.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Task {
    /// Chairs, segmented into seat, back, leg and arm (the paper's classes) and `other`.
    Chair,
    /// Tables, segmented into top and leg (ShapeNet-Part's table classes) and `other`.
    Table,
}

impl Task {
    /// Both tasks, in report order.
    pub const ALL: [Task; 2] = [Task::Chair, Task::Table];

    /// The library category (`chair`, `table`).
    pub fn category(self) -> &'static str {
        match self {
            Task::Chair => "chair",
            Task::Table => "table",
        }
    }

    /// The part classes the network predicts, in class-id order. The last is always
    /// `other`: parts whose semantic name the task does not segment (a drawer under a table
    /// top, a chair's tray) and parts without one.
    pub fn classes(self) -> &'static [&'static str] {
        match self {
            Task::Chair => &["seat", "back", "leg", "arm", "other"],
            Task::Table => &["top", "leg", "other"],
        }
    }

    /// The class id of a part with semantic name `semantic`.
    ///
    /// The grouping follows PartNet's hierarchy, where a chair's seat holds its seat frame
    /// and a chair's or table's base holds its legs, feet, stretchers, pedestal and castors:
    ///
    /// - chair: `seat` ← seat, cushion, apron; `back` ← back; `leg` ← leg, foot, base,
    ///   column, stretcher, frame, footrest, wheel; `arm` ← arm;
    /// - table: `top` ← top; `leg` ← leg, foot, base, column, stretcher, frame, rail, apron;
    /// - everything else is `other`.
    ///
    /// ```
    /// use fame_augment::Task;
    /// use fame_geom::Semantic;
    /// assert_eq!(Task::Chair.class_of(Some(&Semantic::SEAT)), 0);
    /// assert_eq!(Task::Table.class_of(Some(&Semantic::DRAWER)), 2);
    /// assert_eq!(Task::Chair.class_of(None), 4);
    /// ```
    pub fn class_of(self, semantic: Option<&Semantic>) -> u8 {
        let name = semantic.map(Semantic::as_str).unwrap_or("");
        let class = match self {
            Task::Chair => match name {
                "seat" | "cushion" | "apron" => 0,
                "back" => 1,
                "leg" | "foot" | "base" | "column" | "stretcher" | "frame" | "footrest"
                | "wheel" => 2,
                "arm" => 3,
                _ => 4,
            },
            Task::Table => match name {
                "top" => 0,
                "leg" | "foot" | "base" | "column" | "stretcher" | "frame" | "rail" | "apron" => 1,
                _ => 2,
            },
        };
        class as u8
    }

    /// The functionality labels every hybrid of the task must carry (the paper's
    /// constrained evolution): a chair's sitting and leaning, a table's placement and
    /// support.
    pub fn required_labels(self) -> BTreeSet<Label> {
        match self {
            Task::Chair => [Label::SITTING, Label::LEANING].into(),
            Task::Table => [Label::PLACEMENT, Label::SUPPORT].into(),
        }
    }

    /// How many hybrids the paper added at most: 138 chairs and 100 tables.
    pub fn paper_hybrids(self) -> usize {
        match self {
            Task::Chair => 138,
            Task::Table => 100,
        }
    }
}

impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.category())
    }
}

impl FromStr for Task {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "chair" | "chairs" => Ok(Task::Chair),
            "table" | "tables" => Ok(Task::Table),
            other => Err(format!("{other:?} is not a task (chair or table)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_class_is_reachable_and_other_is_last() {
        for task in Task::ALL {
            let classes = task.classes();
            assert_eq!(*classes.last().unwrap(), "other");
            let reached: BTreeSet<u8> = Semantic::KNOWN
                .iter()
                .map(|n| task.class_of(Some(&Semantic::try_new(n).unwrap())))
                .collect();
            assert_eq!(reached.len(), classes.len(), "{task}");
            assert!(reached.iter().all(|&c| (c as usize) < classes.len()));
            // A class named like a semantic name takes that name.
            for (id, class) in classes.iter().enumerate() {
                if let Ok(s) = Semantic::try_new(class)
                    && s.is_known()
                {
                    assert_eq!(task.class_of(Some(&s)) as usize, id, "{task} {class}");
                }
            }
        }
        assert_eq!("Tables".parse::<Task>().unwrap(), Task::Table);
        assert!("sofa".parse::<Task>().is_err());
    }
}
