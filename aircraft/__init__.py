"""Aircraft data: the NF-15B derivative table and the JSBSim model generated from it."""
