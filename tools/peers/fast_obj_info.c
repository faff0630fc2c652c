/* facetex-peer-fast-obj FILE.obj: the peer of `facetex obj-info` for `facetex bench obj` (tools/bench/bench_obj.cpp).
 *
 * Built only when CMake is given -DFACETEX_PEER_FAST_OBJ=DIR, a folder holding fast_obj.h (thisistherk/fast_obj,
 * fetched into /tmp, never into the repository). It loads the file with fast_obj_read, as a user's program would,
 * and prints the element counts (so the load cannot be optimised away and the bench can check both parsers saw
 * the same file). Exit 0 on success, 1 when fast_obj cannot read the file. */
#define FAST_OBJ_IMPLEMENTATION
#include "fast_obj.h"

#include <stdio.h>

int main(int argc, char** argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: facetex-peer-fast-obj FILE.obj\n");
        return 2;
    }
    fastObjMesh* m = fast_obj_read(argv[1]);
    if (!m) {
        fprintf(stderr, "facetex-peer-fast-obj: %s: cannot read\n", argv[1]);
        return 1;
    }
    unsigned long long corners = 0;
    for (unsigned int i = 0; i < m->face_count; ++i) corners += m->face_vertices[i];
    /* fast_obj counts a dummy element 0 in each attribute array. */
    printf("vertices: %u\ntexcoords: %u\nnormals: %u\npolygons: %u\ncorners: %llu\n", m->position_count - 1,
           m->texcoord_count - 1, m->normal_count - 1, m->face_count, corners);
    fast_obj_destroy(m);
    return 0;
}
