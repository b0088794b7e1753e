//! Directed weighted interaction graphs, their matrices and the consensus predictions of Ren (2004) ch. 3.
