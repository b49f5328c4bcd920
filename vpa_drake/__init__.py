"""vpa-drake: video -> human pose -> G1 retargeting -> tracking policy, verified in Drake."""

__version__ = "0.1.0"
