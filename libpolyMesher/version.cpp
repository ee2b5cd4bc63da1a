// The shared library's own symbol: its version, printed in every utility's banner.
namespace pm
{
const char* polyMesherVersion() { return "0.1.0"; }
} // namespace pm
