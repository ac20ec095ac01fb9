// Test library: a shared object without comutar's entry point.
extern "C" __attribute__((visibility("default"))) int not_a_comutar_plugin() { return 42; }
