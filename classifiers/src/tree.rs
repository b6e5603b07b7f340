//! CART decision trees (weighted), shared by the stumps of AdaBoost and the random forest.
