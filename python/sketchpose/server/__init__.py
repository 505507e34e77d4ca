"""The local web server: the built web app and a JSON API over request/response v1.

``sketchpose serve`` calls :func:`run`, which serves :func:`create_app` on uvicorn. The
modules, each one concern: :mod:`.routes` (the app and its endpoints), :mod:`.actors`
(the default and uploaded actors), :mod:`.exports` (pose files), :mod:`.responses` (JSON
bodies), :mod:`.errors` (the error responses), :mod:`.middleware` (size cap, security
headers), :mod:`.openapi` and :mod:`.run`. They import one way: routes above the rest,
errors and responses at the bottom.
"""

from .errors import ApiError
from .middleware import CONTENT_SECURITY_POLICY
from .routes import DEFAULT_MAX_UPLOAD_BYTES, WEBAPP_DIR, create_app
from .run import bind, config, run, url_of

__all__ = [
    "CONTENT_SECURITY_POLICY",
    "DEFAULT_MAX_UPLOAD_BYTES",
    "WEBAPP_DIR",
    "ApiError",
    "bind",
    "config",
    "create_app",
    "run",
    "url_of",
]
