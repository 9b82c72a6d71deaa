"""The dynamic gait: the DCM plan, the DCM law and stepping to recover."""
