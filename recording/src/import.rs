//! Import of real recordings: one CSV per trial plus a mapping file (TOML)
//! naming which column is which signal, the units, the sample rate, the goal
//! positions and the beep time; resampled to the dataset rate.
