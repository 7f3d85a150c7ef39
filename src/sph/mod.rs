//! SPH building blocks shared by the ISPH and WCSPH steps: kernels, neighbour grid, particle state.
