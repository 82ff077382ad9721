#pragma once
/// \file atomic_file.hpp
/// Output files that are either complete or absent: written under a temporary name in the
/// same directory and renamed over the target at the end (rename is atomic within one file
/// system), so a failure never leaves a half-written result behind.

#include <functional>
#include <string>

namespace shaketraj {

/// Writes `content` to `path` atomically. Throws std::runtime_error (naming the path) when the
/// directory is not writable or the write fails; the temporary file is removed then.
void writeFileAtomically(const std::string& path, const std::string& content);

/// Lets `produce(temporary_path)` create the file (e.g. an external program writing a plot),
/// then renames it to `path`. Returns false, and removes the temporary, when `produce`
/// returns false or leaves no file.
bool produceFileAtomically(const std::string& path, const std::function<bool(const std::string&)>& produce);

/// Creates `directory` and its parents (an output directory). Throws std::runtime_error
/// ("cannot create the output directory ...") when it cannot.
void createOutputDirectory(const std::string& directory);

}  // namespace shaketraj
