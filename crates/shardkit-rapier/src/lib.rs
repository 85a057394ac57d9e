//! Destructible objects in a Rapier world.
