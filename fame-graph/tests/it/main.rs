//! Integration tests of fame-graph.
