// Linked into every wasm32 program with --pre-js (tools/cmake/wasm32-emscripten.cmake): emscripten gives a
// program under node a fixed environment (USER=web_user, PATH=/, ...) and none of node's. The tests read
// FACETEX_UPDATE_REFERENCE, FACETEX_SHARED_DATA and FACETEX_THREADS from theirs (the determinism matrix collects
// every golden hash through FACETEX_UPDATE_REFERENCE), so node's environment is copied into emscripten's ENV
// before main (getenv reads ENV's entries over the defaults).
Module['preRun'] = Module['preRun'] || [];
Module['preRun'].push(function () {
  if (typeof process === 'object' && process.env) Object.assign(ENV, process.env);
});
