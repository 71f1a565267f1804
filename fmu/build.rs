//! Links the FMU's shared library with DF_1_NODELETE (`-z nodelete`): a host's dlclose (fmpy
//! frees the library at every fmi2FreeInstance of the last instance) must not unmap the code
//! that the library's rayon worker threads may still run. The native build was kept mapped by
//! glibc's TLS-destructor reference (__cxa_thread_atexit_impl); the glibc 2.17 build has no
//! such symbol to link against (glibc 2.18 brought it), so it now gets the flag explicitly.
fn main() {
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    println!("cargo:rerun-if-changed=build.rs");
}
