name: paper-erosion-worn
description: as paper-erosion-new with worn metering edges, 50 um edge radius (figures 14, 15)
base: paper-erosion-new
parameters:
  compensator.edge_supply.radius: 50.0e-6
  compensator.edge_feed.radius: 50.0e-6
  compensator.edge_return.radius: 50.0e-6
