// Linked into every program of the sanitizer build (ANYRIG_SANITIZE): dlclose() leaves the
// library loaded. The Vulkan loader closes the driver and the validation layer at instance
// destruction; LeakSanitizer, which checks at exit, then sees the layer's global tables as
// unreachable memory of an unknown module and cannot name the library in its report, so
// tests/sanitizer/lsan.supp could not suppress them by name. (Newer loaders have their own
// switch for this, VK_LOADER_DISABLE_DYNAMIC_LIBRARY_UNLOADING; Debian 12's 1.3.239 does not.)
// A program's own definition of dlclose is the one every library's call resolves to.
extern "C" int dlclose(void*) { return 0; }
