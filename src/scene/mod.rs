//! Lumen scenes (stage 5); placeholder until the scene work lands.
