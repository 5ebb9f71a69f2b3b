//! Every criterion benchmark in one binary, so CI links one bench executable instead of seven
//! (each links the whole crate with rerun and arrow). Run a group by its name as a filter:
//! `cargo bench -- closed_form`, `-- sim`, `-- clearance`, `-- cutting`, `-- cm_`, `-- plaque`,
//! `-- study`; `cargo bench` runs them all.

mod clearance;
mod closed_form;
mod cm;
#[cfg(feature = "record")]
mod cutting;
mod plaque;
mod sim_stroke;
#[cfg(feature = "study")]
mod study;

fn main() {
    closed_form::benches();
    sim_stroke::benches();
    clearance::benches();
    cm::benches();
    plaque::benches();
    #[cfg(feature = "record")]
    cutting::benches();
    #[cfg(feature = "study")]
    study::benches();
    criterion::Criterion::default().configure_from_args().final_summary();
}
