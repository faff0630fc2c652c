// libstdc++'s throw helpers for a program built with -fno-exceptions (the core without an OS): the header code
// of std::vector, std::string and std::function still calls them on conditions the C API's limits rule out
// (a size over max_size(), an empty std::function). Defined here, they keep libstdc++'s exception machinery
// (and its emergency heap, allocated at startup) out of the image; reaching one ends the program with a message.
#include "baremetal.h"

#include <bits/functexcept.h>

namespace {
[[noreturn]] void die(const char* what) {
    bm_write("facetex baremetal: ");
    bm_write(what);
    bm_write(" (exceptions are off)\n");
    bm_exit(0);
}
}  // namespace

namespace std {
void __throw_bad_alloc() { die("std::bad_alloc"); }
void __throw_bad_array_new_length() { die("std::bad_array_new_length"); }
void __throw_bad_function_call() { die("std::bad_function_call"); }
void __throw_length_error(const char*) { die("std::length_error"); }
void __throw_logic_error(const char*) { die("std::logic_error"); }
void __throw_out_of_range(const char*) { die("std::out_of_range"); }
void __throw_out_of_range_fmt(const char*, ...) { die("std::out_of_range"); }
void __throw_invalid_argument(const char*) { die("std::invalid_argument"); }
void __throw_bad_cast() { die("std::bad_cast"); }
void __throw_runtime_error(const char*) { die("std::runtime_error"); }
}  // namespace std

// libstdc++'s own compiled members (std::string's, built with exceptions) refer to the exception runtime, whose
// allocator (eh_alloc.o) would be linked with them and reserve its emergency pool from malloc at startup. Nothing
// here ever throws (the helpers above end the program first), so these four replace that allocator: the image
// then takes no byte from newlib's heap on the way to a render.
extern "C" {
void* __cxa_allocate_exception(unsigned int) noexcept { die("__cxa_allocate_exception"); }
void __cxa_free_exception(void*) noexcept { die("__cxa_free_exception"); }
void* __cxa_allocate_dependent_exception() noexcept { die("__cxa_allocate_dependent_exception"); }
void __cxa_free_dependent_exception(void*) noexcept { die("__cxa_free_dependent_exception"); }
}
