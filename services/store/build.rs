//! Rebuilds the store when a migration is added or changed: `sqlx::migrate!` embeds
//! `migrations/` and `migrations/postgres/` at compile time, and cargo does not watch those
//! folders on its own.

fn main() {
    println!("cargo:rerun-if-changed=../../migrations");
    println!("cargo:rerun-if-changed=../../migrations/postgres");
}
