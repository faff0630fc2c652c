# The core library's undefined symbols (nm -u over libfacetex_core.a) must name no thread, file, heap,
# environment or exception function: the core's "no OS" is checked on what the objects actually call.
#   cmake -DNM=nm -DLIB=libfacetex_core.a -P check_symbols.cmake
execute_process(COMMAND ${NM} -u -C ${LIB} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} -u ${LIB} failed (${rc})")
endif()
set(forbidden
  "pthread_" "std::thread" "std::mutex" "malloc$" "calloc$" "realloc$" "^free$" "aligned_alloc" "posix_memalign"
  "^open$" "^open64$" "^close$" "^read$" "^pread" "^fopen" "^fread" "^fwrite" "^mmap" "^munmap" "^madvise"
  "^stat" "^fstat" "sysconf" "getenv" "__cxa_throw" "__cxa_begin_catch" "__cxa_rethrow" "_Unwind_Resume"
  "__gxx_personality" "typeinfo for" "std::rethrow_exception" "stbi_" "libdeflate_")
string(REPLACE "\n" ";" lines "${out}")
set(bad "")
foreach(line ${lines})
  string(STRIP "${line}" sym)
  string(REGEX REPLACE "^U +" "" sym "${sym}")
  foreach(f ${forbidden})
    if(sym MATCHES "${f}")
      list(APPEND bad "${sym}")
    endif()
  endforeach()
endforeach()
if(bad)
  list(REMOVE_DUPLICATES bad)
  string(REPLACE ";" "\n  " bad "${bad}")
  message(FATAL_ERROR "libfacetex_core needs symbols a core without an OS must not use:\n  ${bad}")
endif()
message(STATUS "libfacetex_core: no thread, file, heap, environment or exception symbol")
