"""Ground truth read from the rendered surface itself: at each pixel, the triangle the
triangle pass found and the exact point on it (:mod:`.surface`), and from those the flow
to the neighbouring frames (:mod:`.flow`), the shading normals (:mod:`.normals`) and the
body-part labels (:mod:`.parts`); the COCO keypoint file (:mod:`.coco`, :mod:`.rle`) and
the files each output is saved as (:mod:`.files`)."""
