// The sketchpose server the page was loaded from.
import { ApiClient } from "../api";

export const api = new ApiClient();
