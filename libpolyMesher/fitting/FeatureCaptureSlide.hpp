// FeatureCaptureSlide: once the chain points sit on their feature curves, where along
// the curve each one sits is still free. Projection leaves them where their nearest
// curve point is, and near corners that puts the ends of the short boundary edges of the
// dual at places where the small internal faces hanging off the chain separate two cells
// lying along the curve, not across it (non-orthogonality 65 to 70 degrees next to box
// corners, which the fitting's quality bound then undoes, leaving the corner uncaught).
// Each chain point here slides along its curve, between its chain neighbours, to the
// place among a few candidates that makes the worst non-orthogonality of the faces of its
// cells least, without flattening a decomposition tet. Points of one colour share no cell
// and move together through SafeMove; a point that SafeMove takes only part of the way
// stays where it was (a chord of a curved curve would leave the curve).
#pragma once

#include <vector>

#include "fitting/CellGeometry.hpp"
#include "fitting/FeatureChains.hpp"
#include "fitting/MeshAddressing.hpp"
#include "fitting/SafeMove.hpp"

namespace pm
{
struct ChainSlideOptions
{
    int nPasses = 4;        // over all colours
    int nCandidates = 4;    // each side of the point's place
    double stepSize = 0.15; // between candidates, times the local cell size
    double minGain = 0.25;  // degrees of worst non-orthogonality a slide must win
    SafeMoveOptions safe;
};

struct ChainSlideResult
{
    label nSlid = 0;   // point moves over all passes
    label nPoints = 0; // points that may slide
};

// slides[c]: per curve, for each point of chains[c], whether it may slide (on the curve;
// never the two ends). size: local cell size per point.
ChainSlideResult slideChainPoints(PolyMesh& mesh, const MeshAddressing& addr,
                                  const FeatureCurves& curves,
                                  const std::vector<std::vector<label>>& chains,
                                  const std::vector<std::vector<char>>& slides,
                                  const std::vector<double>& size, const ChainSlideOptions& options,
                                  FittingGeometry& geom);
} // namespace pm
