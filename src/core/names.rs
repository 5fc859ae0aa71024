//! One table per named choice. Each enum that the command line, the explorer and saved settings
//! spell out (solvers, channel orders, …) lists its variants once, each with its spelling and a
//! one-line description; parsing, printing, `metamer curves` and the explorer's menus all read that
//! table, so a new variant is added in one place and no list can fall out of step with another.

use crate::core::error::{Error, Result};

/// One entry of a choice's table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Named<T: 'static> {
    /// The value.
    pub value: T,
    /// How it is spelled on the command line and in saved settings.
    pub name: &'static str,
    /// What it is, in one line (the CLI's list and the explorer's tooltip).
    pub help: &'static str,
}

/// A choice with a table of [`Named`] variants.
pub trait Choice: Copy + PartialEq + 'static {
    /// What the choice is called in messages (`solver`, `channel order`).
    const KIND: &'static str;
    /// Every variant, in the order lists show them.
    const TABLE: &'static [Named<Self>];

    /// The variant spelled `name`; an unknown name lists the valid ones.
    fn parse(name: &str) -> Result<Self> {
        Self::TABLE
            .iter()
            .find(|n| n.name == name)
            .map(|n| n.value)
            .ok_or_else(|| Error::UnknownName {
                kind: Self::KIND,
                name: name.into(),
                valid: Self::names().join(", "),
            })
    }

    /// The spelling [`Choice::parse`] reads back.
    fn name(&self) -> &'static str {
        self.entry().name
    }

    /// The one-line description.
    fn help(&self) -> &'static str {
        self.entry().help
    }

    /// This variant's entry of the table.
    fn entry(&self) -> &'static Named<Self> {
        Self::TABLE
            .iter()
            .find(|n| n.value == *self)
            .expect("every variant is in its table")
    }

    /// Every spelling, in table order.
    fn names() -> Vec<&'static str> {
        Self::TABLE.iter().map(|n| n.name).collect()
    }

    /// Every (spelling, description) pair, in table order (for listings).
    fn rows() -> Vec<(&'static str, &'static str)> {
        Self::TABLE.iter().map(|n| (n.name, n.help)).collect()
    }
}
