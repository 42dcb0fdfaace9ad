// The source of kcontact_test_pch (tests/CMakeLists.txt), the target that builds the tests'
// precompiled header: it has to compile something.
