"""The GL-free render model: styles, property, camera, lighting, cube sizes, the NumPy twins, actor and mapper."""
