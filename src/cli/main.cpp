// main() of the facetex CLI: the huge-page re-exec (facetex/io.hpp), then run_main (src/cli/cli.hpp), which
// holds the whole command line's handling so that the tests can also run it inside their own process.
#include "cli.hpp"

#include "facetex/io.hpp"

#include <string>
#include <vector>

int main(int argc, char** argv) {
    facetex::reexec_with_huge_pages(argc, argv);
    return facetex::cli::run_main(std::vector<std::string>(argv, argv + argc));
}
