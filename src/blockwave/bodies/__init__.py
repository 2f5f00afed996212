"""Rigid bodies as penalised fluid: their shapes on the grid, their rigid motion from the
flow, the penalty and Brinkman terms that hold them, and (:mod:`.collision`) the collision
model that drives them apart."""
