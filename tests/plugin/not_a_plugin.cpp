// A shared library with neither of the plugin's symbols.
extern "C" __attribute__((visibility("default"))) int not_a_control_law_plugin() { return 0; }
