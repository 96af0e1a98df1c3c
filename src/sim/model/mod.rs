//! Vehicle models and canonical forms (chapter 1).
