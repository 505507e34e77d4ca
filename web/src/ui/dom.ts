// The page's elements by id (web/index.html).
export const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
