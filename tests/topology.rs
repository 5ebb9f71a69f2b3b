//! The lancet's chain is Stephenson's six-bar with one degree of freedom and two loops, and the
//! enumeration of six-link one-DOF chains finds exactly Watt's and Stephenson's.

use microlancet::topology::{enumerate_six_link_one_dof_chains, ChainType, KinematicChain};

#[test]
fn lancet_chain_counts() {
    let c = KinematicChain::lancet();
    assert_eq!((c.link_count(), c.pair_count()), (6, 7));
    assert_eq!(c.mobility(), 1);
    assert_eq!(c.independent_loops(), 2);
    assert_eq!(c.classify(), ChainType::Stephenson);
    assert_eq!(c.ternary_links(), vec![0, 3]); // links 1 and 4
    let adj = c.adjacency_matrix();
    assert_eq!(adj, adj.transpose());
    assert_eq!(adj.iter().map(|&v| v as usize).sum::<usize>(), 14);
    let inc = c.incidence_matrix();
    for j in 0..inc.ncols() {
        assert_eq!(inc.column(j).iter().map(|&v| v as usize).sum::<usize>(), 2);
    }
    // Section 2.7: with frame 1, inputs among links 2, 5, 6; the floating binary link 3 as output.
    let (inputs, outputs) = c.input_output_candidates(0);
    assert_eq!(inputs, vec![1, 4, 5]);
    assert_eq!(outputs, vec![2]);
}

#[test]
fn exactly_two_six_link_one_dof_chains() {
    let chains = enumerate_six_link_one_dof_chains();
    assert_eq!(chains.len(), 2);
    let mut kinds: Vec<ChainType> = chains.iter().map(KinematicChain::classify).collect();
    kinds.sort_by_key(|k| format!("{k:?}"));
    assert_eq!(kinds, vec![ChainType::Stephenson, ChainType::Watt]);
    for c in &chains {
        assert_eq!(c.mobility(), 1);
        assert_eq!(c.independent_loops(), 2);
    }
}
