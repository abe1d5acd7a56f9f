// The host of the tests' precompiled header (tests/CMakeLists.txt): a test binary with no test,
// compiled with the test binaries' flags so that each of them can reuse the header.
