// libFuzzer target for the polyMesh file parsers. The first byte picks the file kind
// (points, faces, owner-like label list, boundary, zones, gzip-wrapped); the rest is
// the file content. Bad input must end in pm::FatalError, never a crash or a hang.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "mesh/PolyMeshIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size < 1) return 0;
    static const bool quiet = (pm::setInfoQuiet(true), true);
    (void)quiet;
    const int kind = data[0] % 8;
    std::string_view content(reinterpret_cast<const char*>(data + 1), size - 1);
    try
    {
        std::string gunzipped;
        if (kind == 7)
        {
            // Decompress first, then parse as faces (the largest parser).
            gunzipped = pm::polyMeshIO::maybeGunzip(content, "fuzz.gz");
            content = gunzipped;
        }
        switch (kind)
        {
        case 0:
            pm::polyMeshIO::parsePoints(content, "points");
            break;
        case 1:
        case 7:
        {
            std::vector<pm::label> offsets, vertices;
            pm::polyMeshIO::parseFaces(content, "faces", offsets, vertices);
            break;
        }
        case 2:
            pm::polyMeshIO::parseLabelList(content, "owner");
            break;
        case 3:
            pm::polyMeshIO::parseBoundary(content, "boundary");
            break;
        case 4:
            pm::polyMeshIO::parseZones(content, "cellZones", "cell");
            break;
        case 5:
            pm::polyMeshIO::parseZones(content, "faceZones", "face");
            break;
        case 6:
            pm::polyMeshIO::parseHeader(content, "header");
            break;
        }
    }
    catch (const pm::FatalError&)
    {
    }
    return 0;
}
