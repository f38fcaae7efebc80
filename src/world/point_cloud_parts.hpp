#pragma once
// Helpers the PCD and PLY readers share (internal to saga::world).
#include <string>
#include <vector>

namespace saga::world::detail {

// Reads one header line starting at pos (without its end of line); false at the end of the data.
bool next_line(const std::string& data, size_t& pos, std::string& line);
// The whitespace-separated tokens of a line.
std::vector<std::string> split(const std::string& line);
bool host_is_little_endian();
// One scalar of `type` ('F' float, 'U' unsigned, 'I' signed) and `size` bytes (1, 2, 4, 8; 4 or
// 8 for 'F') at p, byte-swapped first when `swap`.
double read_scalar(const unsigned char* p, char type, int size, bool swap);
// Appends a float's 4 bytes, byte-swapped when `swap`.
void append_float(std::string& s, float f, bool swap);

}  // namespace saga::world::detail
