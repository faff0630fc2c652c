# Cross toolchain for the determinism matrix's i686 leg (Debian g++-i686-linux-gnu):
#   cmake -S . -B build-i686 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/i686-linux-gnu.cmake
# 32-bit x86 with SSE2 arithmetic (-msse2 -mfpmath=sse): x87's 80-bit intermediates would change output bytes,
# and facetex/common.hpp refuses to compile without SSE2 floating point on i386.
# The programs are linked statically (-static), and run natively where the host's kernel executes 32-bit x86
# code (IA32 emulation, on in Debian's kernels), else under qemu-i386: a probe at configure time runs a static
# i686 program and records the choice in FACETEX_I686_EMULATOR (empty: native; else the emulator). Static,
# because Debian 12's qemu-user 7.2 never returns from the first pthread_create of a program that glibc 2.36's
# dynamic loader started (a three-line std::thread program hangs after its rt_sigprocmask, before any clone),
# while the same program linked -static runs and joins its thread (measured, both); and a static program needs
# no loader or library path on a native host either. Nothing of i386 is installed.
# The host's CPU decides the SIMD dispatch (AVX2 where it has it; FACETEX_SIMD=sse2 or scalar caps it).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR i686)
set(CMAKE_C_COMPILER i686-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER i686-linux-gnu-g++)
set(CMAKE_C_FLAGS_INIT "-msse2 -mfpmath=sse")
set(CMAKE_CXX_FLAGS_INIT "-msse2 -mfpmath=sse")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
if(NOT DEFINED CACHE{FACETEX_I686_EMULATOR})
  set(_probe ${CMAKE_BINARY_DIR}/facetex-i686-probe)
  file(WRITE ${_probe}.c "int main(void) { return 0; }\n")
  execute_process(COMMAND i686-linux-gnu-gcc -static ${_probe}.c -o ${_probe} RESULT_VARIABLE _built
                  OUTPUT_QUIET ERROR_QUIET)
  set(_ran 1)
  if(_built EQUAL 0)
    execute_process(COMMAND ${_probe} RESULT_VARIABLE _ran OUTPUT_QUIET ERROR_QUIET)
  endif()
  if(_ran EQUAL 0)
    set(_emu "")
  else()
    set(_emu qemu-i386)
  endif()
  set(FACETEX_I686_EMULATOR "${_emu}" CACHE STRING "how the i686 programs run: empty = natively; else this emulator")
  file(REMOVE ${_probe} ${_probe}.c)
endif()
if(FACETEX_I686_EMULATOR)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${FACETEX_I686_EMULATOR})
endif()
set(FACETEX_CROSS_TRIPLE i686-linux-gnu)
set(FACETEX_CROSS_DEFLATE i386)
set(FACETEX_CROSS_LIBDIR i386-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/cross-linux-common.cmake)
