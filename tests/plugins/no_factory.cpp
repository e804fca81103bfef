// A shared library that is not a controller plugin: it exports neither the factory nor the ABI
// version (what the loader sees when given some other library).
extern "C" __attribute__((visibility("default"))) int skyprune_test_not_a_controller() { return 42; }
