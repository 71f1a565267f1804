//! Cohesive beam stiffness (helper B).
