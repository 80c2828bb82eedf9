#pragma once
// What a tool wrote into a folder output, so that replacing the folder never deletes a file the
// user put there (docs/architecture.md, Safety of your data). The folder's marker
// (`.granudrop-output`) holds the tool's name on its first line; on commit the tool lists every
// entry it wrote, with each file's size, below it. Before an earlier output folder is replaced,
// anything not in that list, or a listed file whose size has changed, is the user's: the
// replacement is refused with a message naming it. A marker from before the list existed (the
// tool's name only) says nothing about the files and is accepted as before.
#include <filesystem>
#include <optional>
#include <string>

namespace gd {

// The file that marks a folder as a granudrop output; it holds the tool's name.
inline constexpr const char* kOutputMarker = ".granudrop-output";

// Rewrites the marker of `dir` (a finished partial folder) with its tool's name and the list of
// everything now in it; errors name `display` (the output's final name).
void write_output_manifest(const std::filesystem::path& dir, const std::string& display);

// The first entry of an earlier output folder that its tool did not write (or that changed
// since), with the reason, as "notes.txt (not written by track)"; nullopt when there is none or
// the marker predates the list.
std::optional<std::string> foreign_entry(const std::filesystem::path& dir);

}  // namespace gd
