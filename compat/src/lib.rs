//! Checks of `caustics` against what its users bring: a glam of another version (the one a game
//! engine uses) passed in through `mint`, and the options, lights and materials written and read
//! back through serde. The checks are this package's tests (`cargo test -p caustics-compat`);
//! the library itself is empty.
