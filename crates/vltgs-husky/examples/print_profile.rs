//! Prints the Husky profile as TOML, every key, for a user to copy and edit:
//! `cargo run -p vltgs-husky --example print_profile > my_robot.toml`

fn main() {
    print!("{}", vltgs_husky::Profile::husky().to_toml_string());
}
