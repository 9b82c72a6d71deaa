"""The offline gait plan's parameters, their valid region and the footholds they give."""
