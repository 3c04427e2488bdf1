"""Fits of time series: estimates, weighted lines, clock rates, the shear state, growth rates."""
