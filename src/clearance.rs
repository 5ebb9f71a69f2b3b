//! Wall clearance (stage 6); placeholder until the clearance work lands.
