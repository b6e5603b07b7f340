//! The one integration-test binary of the `agents` package: each module is one
//! behaviour of the virtual partners, shown without the physics engine (one
//! binary per package, so the dependency tree links once).

mod partner_reacts_to_what_it_feels;
