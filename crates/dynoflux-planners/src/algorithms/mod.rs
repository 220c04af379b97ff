//! The planners, one file each: a typed parameter struct (declared with
//! `parameters!`) and a [`Strategy`](crate::Strategy) built from the
//! toolbox. Registered in `registry.rs`.

pub(crate) mod ist_db_rrt;
pub(crate) mod kist;
pub(crate) mod naive_db_rrt;
pub(crate) mod st_db_rrt;
pub(crate) mod st_gbrrt;

#[cfg(test)]
mod tests;
