//! Writes the bridge fixture's viewer page to a file (first argument, default
//! `bridge.html` in the current directory), to open in a browser by hand.
//!
//! ```sh
//! cargo run -p macc-view --example bridge_page -- /tmp/bridge.html
//! ```

fn main() -> Result<(), macc_view::ViewError> {
    let out = std::env::args_os()
        .nth(1)
        .unwrap_or_else(|| "bridge.html".into());
    macc_view::write_html(&macc_view::fixture::bridge(), &out)?;
    println!("wrote {}", std::path::Path::new(&out).display());
    Ok(())
}
