// The test program's main: Catch2's own, with two warnings always on, so that a test that checks
// nothing fails instead of passing in silence:
// - NoTests: a run whose filter matches no test case exits non-zero. catch_discover_tests gives
//   each ctest entry the test's name as its filter; a name it has mangled (a ';' splits one in
//   two) would otherwise print "No tests ran" and pass.
// - NoAssertions: a test case that reaches no assertion fails.
// Catch2 v2 takes one -w on the command line, so they are set here; -w adds to them.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
    Catch::Session session;
    session.configData().warnings =
        Catch::WarnAbout::What(Catch::WarnAbout::NoAssertions | Catch::WarnAbout::NoTests);
    if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
    return session.run();
}
