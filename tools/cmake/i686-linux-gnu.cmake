# Cross toolchain for the determinism matrix's i686 leg (Debian g++-i686-linux-gnu):
#   cmake -S . -B build-i686 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/i686-linux-gnu.cmake
# 32-bit x86 with SSE2 arithmetic (-msse2 -mfpmath=sse): x87's 80-bit intermediates would change output bytes,
# and facetex/common.hpp refuses to compile without SSE2 floating point on i386.
# Tests run natively on the x86-64 host, which executes 32-bit x86 code itself (the kernel's IA32 emulation,
# on in Debian's kernels), through the cross toolchain's own loader and libraries (CTest uses
# CMAKE_CROSSCOMPILING_EMULATOR; nothing of i386 is installed). Not under qemu-i386: Debian 12's qemu-user 7.2
# never returns from the first pthread_create of a program linked with this glibc 2.36 (a three-line std::thread
# program hangs after its rt_sigprocmask, before any clone), so every test that reached the thread pool hung.
# The host's CPU decides the SIMD dispatch (AVX2 where it has it; FACETEX_SIMD=sse2 or scalar caps it).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR i686)
set(CMAKE_C_COMPILER i686-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER i686-linux-gnu-g++)
set(CMAKE_C_FLAGS_INIT "-msse2 -mfpmath=sse")
set(CMAKE_CXX_FLAGS_INIT "-msse2 -mfpmath=sse")
set(CMAKE_CROSSCOMPILING_EMULATOR /usr/i686-linux-gnu/lib/ld-linux.so.2 --library-path /usr/i686-linux-gnu/lib)
set(FACETEX_CROSS_TRIPLE i686-linux-gnu)
set(FACETEX_CROSS_DEFLATE i386)
set(FACETEX_CROSS_LIBDIR i386-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-common.cmake)
