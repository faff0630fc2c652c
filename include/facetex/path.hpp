// facetex/path.hpp — file names as strings ('/' separated, POSIX): the folder and file parts of a path, joining
// a relative name to a folder, and whether a regular file is there. No normalisation ("a/../b" stays as it is).
#pragma once

#include <string>

namespace facetex {

// True when `path` names a regular file (after following symbolic links); false for folders, missing
// paths and anything stat(2) cannot reach.
bool file_exists(const std::string& path);

// `name` resolved against the folder `dir`: name itself when it is empty or absolute or dir is empty, else
// dir + "/" + name (no second '/' when dir ends in one).
std::string join_path(const std::string& dir, const std::string& name);

// The folder part of a path: everything before the last '/'; "." when there is none, "/" for "/name".
std::string dir_name(const std::string& path);

// The file part of a path: everything after the last '/' (the whole path when there is none).
std::string base_name(const std::string& path);

}  // namespace facetex
