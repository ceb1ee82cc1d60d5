"""The Gymnasium environments: Detect, Diagnose and Maintain, scalar and natively batched."""
