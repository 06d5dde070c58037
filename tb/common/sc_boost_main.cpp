// Debian's libsystemc provides main() and calls sc_main(); Boost.Test's own main would
// clash, so SystemC testbenches hand control to Boost.Test from here.  Each test file
// defines its suite with BOOST_AUTO_TEST_CASE as usual (no BOOST_TEST_MODULE).
#include <boost/test/unit_test.hpp>
#include <cstdlib>

#include <systemc>

static bool init_unit_test() { return true; }

// Keep the SystemC banner out of the test log (libsystemc prints it before sc_main).
static const int quiet_banner = setenv("SC_COPYRIGHT_MESSAGE", "DISABLE", 0);

int sc_main(int argc, char* argv[]) {
  return boost::unit_test::unit_test_main(&init_unit_test, argc, argv);
}
